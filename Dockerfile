FROM python:3.11-slim
WORKDIR /app
COPY pyproject.toml README.md ./
COPY server ./server
COPY web ./web
COPY robots ./robots
RUN pip install --no-cache-dir -e .
# compile the numba kernels into the image (a container then starts in a second)
RUN python -c "from server.models.warmup import compile_kernels; compile_kernels()"
EXPOSE 8000 8080
CMD ["robolab", "serve", "--host", "0.0.0.0"]
