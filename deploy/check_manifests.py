#!/usr/bin/env python3
"""Checks deploy/k8s offline, where no API server is at hand for
`kubectl apply --dry-run=server`: renders it with `kubectl kustomize`, parses every
object and checks what must agree between the manifests, the nginx configuration
and docker/compose.yaml. Exit 1 with the reasons when something does not.
    deploy/check_manifests.py"""
import pathlib
import re
import subprocess
import sys

import yaml

here = pathlib.Path(__file__).resolve().parent
rendered = subprocess.run(
    ["kubectl", "kustomize", str(here / "k8s"), "--load-restrictor", "LoadRestrictionsNone"],
    check=True, capture_output=True, text=True).stdout
objects = {(o["kind"], o["metadata"]["name"]): o for o in yaml.safe_load_all(rendered) if o}
problems = []


def need(condition, message):
    if not condition:
        problems.append(message)


for kind, name in objects:
    need(objects[(kind, name)].get("apiVersion"), f"{kind}/{name} has no apiVersion")
sts = objects[("StatefulSet", "posestream")]
pod = sts["spec"]["template"]["spec"]
server = pod["containers"][0]
args = server["args"]
grace = next(int(re.match(r"--shutdown_grace=(\d+)s", a).group(1)) for a in args if a.startswith("--shutdown_grace="))
need(pod["terminationGracePeriodSeconds"] > grace + 5,
     "terminationGracePeriodSeconds must exceed --shutdown_grace with room for snapshots")
store = next((a.split("=", 1)[1] for a in args if a.startswith("--snapshot_store=")), None)
need("--snapshot_shared" in args and (store or any(a.startswith("--snapshot_dir=") for a in args)),
     "replicas need a shared snapshot store")
ports = {p["name"]: p["containerPort"] for p in server["ports"]}
for probe in ("readinessProbe", "livenessProbe"):
    need(server[probe]["grpc"]["port"] == ports["grpc"], f"{probe} must check grpc.health.v1 on the gRPC port")
need(server["resources"]["limits"]["cpu"] == "2", "each replica gets 2 CPUs")
scrape = sts["spec"]["template"]["metadata"].get("annotations", {})
need(scrape.get("prometheus.io/scrape") == "true" and scrape.get("prometheus.io/port") == str(ports["metrics"])
     and scrape.get("prometheus.io/path") == "/metrics",
     "the pods' prometheus.io annotations must name the metrics port and /metrics")
svc = objects[("Service", "posestream")]
need(svc["spec"]["clusterIP"] == "None", "the replicas' Service must be headless")
need(sts["spec"]["serviceName"] == "posestream", "the StatefulSet must name the headless Service")
pdb = objects[("PodDisruptionBudget", "posestream")]
need(pdb["spec"]["selector"]["matchLabels"] == sts["spec"]["selector"]["matchLabels"], "the PDB must select the replicas")
volumes = {v["name"]: v for v in pod["volumes"]}
need(volumes["models"]["configMap"]["name"] in {n for k, n in objects if k == "ConfigMap"}, "the models ConfigMap is missing")
if store:
    # Redis: the URL must name a Service here whose port reaches the Redis pods.
    url = re.fullmatch(r"redis://([a-z0-9.-]+):(\d+)/(\d+)", store)
    need(url, f"--snapshot_store={store} is not redis://HOST:PORT/DB")
    host = url.group(1).split(".")[0] if url else ""
    redis_svc = objects.get(("Service", host))
    need(redis_svc, f"--snapshot_store names {host}, which is no Service of deploy/k8s")
    if redis_svc and url:
        svc_port = next((p for p in redis_svc["spec"]["ports"] if p["port"] == int(url.group(2))), None)
        need(svc_port, f"the Service {host} has no port {url.group(2)}")
        backends = [o for (k, _), o in objects.items() if k == "StatefulSet" and
                    o["spec"]["selector"]["matchLabels"] == redis_svc["spec"]["selector"]]
        need(len(backends) == 1, f"the Service {host} must select one Redis StatefulSet")
        if backends and svc_port:
            redis = backends[0]["spec"]["template"]["spec"]["containers"][0]
            need(svc_port["targetPort"] in {p["name"] for p in redis["ports"]},
                 f"the Service {host}'s targetPort is not a port of its Redis")
            need("--save" in redis["args"] and "--appendonly" in redis["args"],
                 "Redis keeps snapshots in memory only (--save '' --appendonly no)")
else:
    pvc = objects[("PersistentVolumeClaim", volumes["snapshots"]["persistentVolumeClaim"]["claimName"])]
    need("ReadWriteMany" in pvc["spec"]["accessModes"], "the snapshot store must be ReadWriteMany")

nginx = (here / "nginx" / "posestream.conf").read_text()
need("hash $http_x_session_id consistent;" in nginx, "nginx must hash on x-session-id")
upstreams = re.findall(r"server posestream-(\d+)\.posestream\.default\.svc\.cluster\.local:(\d+)", nginx)
need(len(upstreams) == sts["spec"]["replicas"], "nginx must list every replica")
need(all(int(p) == ports["grpc"] for _, p in upstreams), "nginx must use the gRPC port")

compose = yaml.safe_load((here.parent / "docker" / "compose.yaml").read_text())["services"]["server"]
compose_grace = int(re.match(r"(\d+)s", compose["command"][compose["command"].index("--shutdown_grace") + 1]).group(1))
need(compose_grace == grace, "compose and the StatefulSet must use the same --shutdown_grace")
need(compose["deploy"]["resources"]["limits"]["cpus"] == "2", "compose gives the server 2 CPUs too")

if problems:
    print("\n".join(f"FAIL: {p}" for p in problems))
    sys.exit(1)
print(f"deploy/k8s: {len(objects)} objects rendered and consistent with nginx and compose")
