FROM python:3.11-slim
WORKDIR /app
COPY pyproject.toml README.md ./
COPY server ./server
COPY web ./web
COPY robots ./robots
RUN pip install --no-cache-dir -e .
EXPOSE 8000 8080
CMD ["robolab", "serve", "--host", "0.0.0.0"]
