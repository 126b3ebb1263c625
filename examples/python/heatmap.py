"""Optimise the default (thesis) scenario and plot plane I's force-index heat map."""
import sys
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt
import rehab_layout as rl

plane = rl.optimise()["planes"][0]
m, best = plane["map"], plane["grid"]["force"]["base"]
plt.pcolormesh(m["x"], m["y"], m["force"].T, shading="nearest")
plt.colorbar(label="force index I_av"); plt.plot(best[0], best[1], "r*", ms=14)
plt.xlabel("x (m)"); plt.ylabel("y (m)"); plt.title(f"plane {plane['name']} (z = {plane['z']} m)")
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "heatmap.png", dpi=120)
