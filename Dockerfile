# One image for every wary service; compose.yaml picks the command.
FROM python:3.11-slim

# MuJoCo's physics and ray casts need no GL; libgomp is torch's OpenMP runtime.
RUN apt-get update \
    && apt-get install -y --no-install-recommends libgomp1 \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /app
# Dependencies first, so editing the code does not reinstall torch. Pass
# --build-arg PIP_EXTRA_INDEX_URL=<a CPU wheel index> for a smaller CPU-only torch.
ARG PIP_EXTRA_INDEX_URL=
COPY pyproject.toml README.md ./
RUN mkdir common navpolicy navsim services wary && pip install --no-cache-dir -e . && rm -rf common navpolicy navsim services wary
# Services find worlds/ and models/ beside their packages, so the tree stays as in git.
COPY . .
ENV PYTHONUNBUFFERED=1 PYTHONPATH=/app
CMD ["wary", "--help"]
