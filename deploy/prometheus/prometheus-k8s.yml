# Scrapes the posestream pods of deploy/k8s (or any pod) that carry the annotations
# prometheus.io/scrape: "true", prometheus.io/port and prometheus.io/path, as
# posestream-statefulset.yaml's pod template does. Give it to a Prometheus running in
# the cluster with a service account that may list and watch pods.
global:
  scrape_interval: 10s
  scrape_timeout: 5s
scrape_configs:
  - job_name: posestream
    kubernetes_sd_configs:
      - role: pod
    relabel_configs:
      - source_labels: [__meta_kubernetes_pod_annotation_prometheus_io_scrape]
        action: keep
        regex: "true"
      - source_labels: [__meta_kubernetes_pod_annotation_prometheus_io_path]
        action: replace
        target_label: __metrics_path__
        regex: (.+)
      # The pod's IP with the annotated port, instead of every declared port.
      - source_labels: [__address__, __meta_kubernetes_pod_annotation_prometheus_io_port]
        action: replace
        regex: ([^:]+)(?::\d+)?;(\d+)
        replacement: $1:$2
        target_label: __address__
      # instance = the replica's stable name (posestream-0, -1, -2), which the
      # dashboard's Server variable lists.
      - source_labels: [__meta_kubernetes_pod_name]
        target_label: instance
      - source_labels: [__meta_kubernetes_namespace]
        target_label: namespace
