# Draws docs/images/scaling_topology.png (the fleet of docs/SCALING.md): /usr/bin/python3 scripts/topology_picture.py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import FancyBboxPatch

fig, ax = plt.subplots(figsize=(10, 5.2))
ax.set_xlim(0, 10); ax.set_ylim(0, 5.2); ax.axis("off")
def box(x, y, w, h, text, color):
    ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc=color, ec="#333"))
    ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=9)
def arrow(x0, y0, x1, y1, text="", dashed=False):
    ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                arrowprops=dict(arrowstyle="->", lw=1.3, ls="--" if dashed else "-", color="#333"))
    if text:
        ax.text((x0 + x1) / 2, (y0 + y1) / 2 + 0.12, text, ha="center", fontsize=8)
box(0.2, 2.2, 1.8, 0.9, "clients\n(posestream replay/load)\nx-session-id on every RPC", "#e8f0fe")
box(3.0, 2.2, 1.9, 0.9, "nginx (or Envoy)\nhash $http_x_session_id\nconsistent", "#fde8d8")
for i, y in enumerate((3.9, 2.2, 0.5)):
    box(6.0, y, 2.0, 0.9, f"posestream-{i}\n2 CPUs, gRPC health,\nsnapshots on drain / every 60", "#e6f4ea")
    arrow(4.95, 2.65, 5.95, y + 0.45)
box(8.6, 2.0, 1.3, 1.3, "shared\nsnapshot\nstore\n(RWX volume)", "#f1f3f4")
for y in (3.9, 2.2, 0.5):
    arrow(8.05, y + 0.45, 8.55, 2.65, dashed=True)
arrow(2.05, 2.65, 2.95, 2.65, "gRPC/HTTP2")
ax.text(5.0, 5.0, "a session's calls go to one replica; when it drains, the ring's next replica restores the session on first use",
        ha="center", fontsize=9, style="italic")
ax.text(6.0, 0.1, "loopback check: the same layout on 127.0.0.1 (deploy/loopback_fleet.sh)", fontsize=8)
fig.tight_layout()
fig.savefig("docs/images/scaling_topology.png", dpi=110)
