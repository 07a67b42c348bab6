FROM python:3.11-slim
# pinocchio's extension links libgomp (OpenMP), which the slim image lacks
RUN apt-get update && apt-get install -y --no-install-recommends libgomp1 && rm -rf /var/lib/apt/lists/*
WORKDIR /app
COPY pyproject.toml README.md ./
COPY server ./server
COPY web ./web
COPY robots ./robots
RUN pip install --no-cache-dir -e .
# compile the numba kernels and the JSON batches' reader and writer into the image (a container on a CPU like the
# build machine's then loads them in a fraction of a second and starts in ~7 s; numba's cache is keyed on the CPU, so
# a container on another CPU compiles once more at its start, 30-45 s)
RUN python -c "from server.models.warmup import compile_kernels; compile_kernels(); \
from server.api import json_passes; json_passes.load()"
# saved robots live in a volume: they outlive the container
ENV ROBOLAB_DATA=/data
VOLUME /data
EXPOSE 8000 8080
CMD ["robolab", "serve", "--host", "0.0.0.0"]
