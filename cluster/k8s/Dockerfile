# syntax=docker/dockerfile:1
# The loopsim image the Kubernetes jobs run (cluster/k8s/sweep-job.yaml, merge-job.yaml): the
# release binary, built with cargo against the system OpenBLAS, on a slim Debian with the
# OpenBLAS runtime, and the repository's scenarios/ and urdf/ in /opt/loopsim (the working
# directory, so that `loopsim test` and `loopsim reproduce` find them as in a checkout).
#
# Build from the repository's root (the context must be the root; only the paths copied below
# are read, so target/ is not sent as long as BuildKit is on, the default since Docker 23):
#
#   docker build -f cluster/k8s/Dockerfile -t loopsim:dev .
#   docker run --rm loopsim:dev test scenarios/cart_pendulum_lqr.toml
#
# Both stages are Debian 12 (bookworm), so the binary's glibc and libopenblas are the ones it
# was linked against. The Rust version is the crate's rust-version (Cargo.toml).

FROM rust:1.95-bookworm AS build
# Not pinned (hadolint DL3008): bookworm has one OpenBLAS, 0.3.21+ds-4, and a pinned version
# would break the build the day Debian replaces it with a security update.
# hadolint ignore=DL3008
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libopenblas-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# What `cargo build` reads: the manifests and lock file, the build script, the sources, and the
# benches the manifest declares ([[bench]] targets must exist for the manifest to load).
COPY Cargo.toml Cargo.lock build.rs ./
COPY crates crates
COPY benches benches
COPY src src
# --locked: exactly the dependency versions of Cargo.lock. The cache mounts keep the registry
# and the target folder between builds of the image (the binary is copied out of the mount).
RUN --mount=type=cache,target=/usr/local/cargo/registry \
    --mount=type=cache,target=/src/target \
    cargo build --release --locked --bin loopsim \
    && cp target/release/loopsim /usr/local/bin/loopsim

FROM debian:bookworm-slim
# hadolint ignore=DL3008
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends libopenblas0 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /usr/local/bin/loopsim /usr/local/bin/loopsim
COPY scenarios /opt/loopsim/scenarios
COPY urdf /opt/loopsim/urdf
WORKDIR /opt/loopsim
# loopsim runs OpenBLAS on one thread itself; this also stops the library from starting one
# thread per core of the node when it loads. The LMI design cache goes to the results volume in
# the jobs (LOOPSIM_CACHE_DIR there); without one it is off rather than in an unwritable $HOME.
ENV OPENBLAS_NUM_THREADS=1 \
    LOOPSIM_CACHE_DIR=off
# An unprivileged user (the jobs' securityContext runs as this uid too).
RUN useradd --uid 10001 --no-create-home --home-dir /nonexistent loopsim
USER 10001
ENTRYPOINT ["loopsim"]
CMD ["--help"]
