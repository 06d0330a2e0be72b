# Image with Debian's YADE + scientific stack and this repo editable-installed.
# Build from the repo root: docker build -f docker/Dockerfile -t lsmpqs-yade .
FROM debian:bookworm
WORKDIR /opt/lsmpqs-yade
COPY . .
# The same install script as CI. The PyPI venv that `make test` also uses is built on
# first use (debian:bookworm has no second Python, so it is a venv of Debian's python).
RUN bash docker/install.sh && rm -rf /var/lib/apt/lists/*
ENV OMP_NUM_THREADS=1
CMD ["make", "fracture"]
