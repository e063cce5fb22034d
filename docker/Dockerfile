# posestream: build with the project's own scripts, run with the runtime libraries only.
#   docker build --network host -f docker/Dockerfile -t posestream .
#   (podman too: podman build --format docker ..., which keeps the HEALTHCHECK)
#   docker run -p 50051:50051 -p 9100:9100 -v $PWD/models:/models:ro posestream
#   scripts/container_check   (builds this image, runs docker/compose.yaml, checks it)
FROM debian:bookworm AS build
COPY . /src
WORKDIR /src
# The same script that CI runs: setup installs the Debian packages, then the whole
# suite is built and run (the tests carry their own data in tests/data/).
# POSESTREAM_SETUP_NO_PLOTS: matplotlib only draws the docs' pictures, and with it
# come scipy and OpenBLAS, which then is the LAPACK that OpenCV loads.
RUN POSESTREAM_SETUP_NO_PLOTS=1 POSESTREAM_BUILD_DIR=/build scripts/test

FROM debian:bookworm-slim AS runtime
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libabsl20220623 libturbojpeg0 \
      libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 libopencv-videoio406 \
      libprometheus-cpp-core1.0 libmicrohttpd12 libhiredis0.14 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin posestream \
    && mkdir -p /models /data \
    && chown posestream:posestream /models /data
COPY --from=build /build/server/posestream-server /build/client/posestream /usr/local/bin/
# Models are mounted (or baked in with a COPY into /models in a derived image). The
# directories belong to posestream so that a fresh named volume does too, and the
# compose stack's one-shot "prepare" service can write a dataset and a model there.
VOLUME /models
USER posestream
EXPOSE 50051 9100
HEALTHCHECK --interval=10s --timeout=4s --start-period=5s --retries=3 \
  CMD ["posestream", "health", "--server", "127.0.0.1:50051"]
ENTRYPOINT ["posestream-server", "--model_dir", "/models", "--address", "0.0.0.0:50051", "--metrics_port", "9100"]
