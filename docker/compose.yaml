# The server and a load-test client, each limited to 2 CPUs.
#   posestream train ... --out models/walking.model; posestream synth --out data/synth
#   docker compose -f docker/compose.yaml up --build
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: posestream:latest
    command: ["--max_sessions", "16", "--shutdown_grace", "10s"]
    ports:
      - "50051:50051"
      - "9100:9100"
    volumes:
      - ../models:/models:ro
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
    entrypoint: ["posestream", "load", "--server", "server:50051", "--dataset", "/data", "--camera", "C1",
                 "--model", "walking", "--sessions", "4", "--frames", "300", "--rate", "60",
                 "--json", "/out/load.json"]
    volumes:
      - ../data/synth:/data:ro
      - ../out:/out
    deploy:
      resources:
        limits:
          cpus: "2"
