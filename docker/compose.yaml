# The server and a load-test client, each limited to 2 CPUs, and a one-shot "prepare"
# service that makes what they need: a small generated dataset and a motion model
# trained on it, in the named volumes "data" and "models" (once; a second `up` finds
# them). Nothing from the host is mounted.
#   docker build --network host -f docker/Dockerfile -t posestream .
#   docker compose -f docker/compose.yaml up        (or podman-compose)
#   scripts/container_check                        (all of it, checked)
#
# The waits are also in the commands (for the model, for the server's grpc.health.v1
# SERVING), so that a compose that ignores depends_on's conditions (podman-compose
# 1.0.3, Debian 12's) runs the stack the same way.
services:
  prepare:
    image: posestream:latest
    entrypoint:
      - /bin/sh
      - -ec
      - |
        if [ ! -f /models/walking.model ]; then
          posestream synth --out /data/synth --seed 1 --cameras C1 --frames 300 \
            --train_frames 600 --background_frames 30
          posestream train --ground_truth /data/synth/S1/Mocap_Data/Walking_3.csv \
            --dataset /data/synth --cameras C1 --out /models/walking.model.partial
          mv /models/walking.model.partial /models/walking.model
        fi
        echo "prepare: /models/walking.model and /data/synth are ready"
    volumes:
      - models:/models
      - data:/data
    deploy:
      resources:
        limits:
          cpus: "2"
  server:
    image: posestream:latest
    depends_on:
      prepare:
        condition: service_completed_successfully
    # The image's entrypoint once the model is there; `command` is its flags.
    entrypoint:
      - /bin/sh
      - -ec
      - |
        until [ -f /models/walking.model ]; do sleep 1; done
        exec posestream-server --model_dir /models --address 0.0.0.0:50051 --metrics_port 9100 "$$@"
      - posestream-server
    command: ["--max_sessions", "16", "--shutdown_grace", "10s"]
    ports:
      - "${POSESTREAM_GRPC_PORT:-50051}:50051"
      - "${POSESTREAM_METRICS_PORT:-9100}:9100"
    volumes:
      - models:/models:ro
    stop_grace_period: 15s   # longer than --shutdown_grace
    deploy:
      resources:
        limits:
          cpus: "2"
  load:
    image: posestream:latest
    depends_on:
      server:
        condition: service_healthy
    entrypoint:
      - /bin/sh
      - -ec
      - |
        until posestream health --server server:50051 >/dev/null 2>&1; do sleep 1; done
        posestream load --server server:50051 --dataset /data/synth --camera C1 \
          --model walking --sessions ${POSESTREAM_LOAD_SESSIONS:-4} \
          --frames ${POSESTREAM_LOAD_FRAMES:-600} --rate ${POSESTREAM_LOAD_RATE:-60} \
          --json /tmp/load.json
        echo "load.json:"
        cat /tmp/load.json
    volumes:
      - data:/data:ro
    deploy:
      resources:
        limits:
          cpus: "2"
volumes:
  models:
  data:
