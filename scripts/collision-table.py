#!/usr/bin/env python3
"""Prints docs/collisions.md's table: for every IK policy, the clinic scenario's optimum per
plane and objective with and without the collision check, and the share of the grid whose
cells lose a pose to the check ($REHAB_LAYOUT, or target/release/rehab-layout built first).

usage: scripts/collision-table.py [SCENARIO.toml]   (default: the clinic scenario)
"""
import csv, io, json, os, subprocess, sys, tempfile

scenario = sys.argv[1] if len(sys.argv) > 1 else "crates/optimiser/data/scenarios/clinic-h170.toml"
binary = os.environ.get("REHAB_LAYOUT", "target/release/rehab-layout")
text = open(scenario).read()

def run(policy, mode):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "s.toml")
        body = text.replace('collision = "check"', f'collision = "{mode}"')
        open(path, "w").write(body)
        out = os.path.join(d, "out")
        summary = json.loads(subprocess.run(
            [binary, "optimise", path, "--ik-policy", policy, "--json", "--out", out, "--threads", "2"],
            check=True, capture_output=True, text=True).stdout)
        shares = {}
        for plane in summary["planes"]:
            rows = list(csv.DictReader(open(os.path.join(out, f"plane-{plane['name']}.csv"))))
            if mode == "check":
                hit = sum(1 for r in rows if int(r["infeasible_poses"]) > 0)
                shares[plane["name"]] = hit / len(rows)
        return summary, shares

print("| policy | plane | objective | off: refined optimum (x, y, z) m, I_av | check: refined optimum, I_av | check: feasible poses, smallest clearance | grid cells losing a pose |")
print("|---|---|---|---|---|---|---|")
for policy in ["seeded", "nearest", "best", "limits"]:
    off, _ = run(policy, "off")
    on, shares = run(policy, "check")
    for p_off, p_on in zip(off["planes"], on["planes"]):
        for name in sorted(p_on["refined"] or p_on["grid"]):
            a = (p_off["refined"] or p_off["grid"])[name]
            b = (p_on["refined"] or p_on["grid"])[name]
            fmt = lambda o: f"({o['base'][0]:.3f}, {o['base'][1]:.3f}, {o['base'][2]:.3f}), {o['value']:.4f}"
            clr = b.get("min_clearance_m")
            pair = " / ".join(b.get("nearest") or [])
            print(f"| {policy} | {p_on['name']} | {name} | {fmt(a)} | {fmt(b)} | "
                  f"{b.get('feasible_poses')}/18, {clr * 1000:.1f} mm ({pair}) | {shares[p_on['name']]:.0%} |"
                  if clr is not None else
                  f"| {policy} | {p_on['name']} | {name} | {fmt(a)} | {fmt(b)} | {b.get('feasible_poses')}/18, - | {shares[p_on['name']]:.0%} |")
