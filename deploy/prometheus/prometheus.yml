# Scrapes the compose stack's server (docker/compose.yaml). Run a Prometheus on the
# stack's network with this file, e.g. with Debian's prometheus package on the host
# (the server's 9100 is published there; change the target to 127.0.0.1:9100), or in a
# container on the compose network, where the service name "server" resolves.
# The Grafana dashboard is deploy/grafana/posestream.json.
global:
  # A 60 Hz stream makes 600 frames between two scrapes; a shorter interval shows a
  # session's start and end, and a scrape costs the server well under a millisecond.
  scrape_interval: 10s
  scrape_timeout: 5s
scrape_configs:
  - job_name: posestream
    metrics_path: /metrics
    static_configs:
      - targets: ["server:9100"]
