#!/usr/bin/python3
"""Side-by-side comparison of triaxial runs on different lateral boundaries (the FE membrane, the
servo cylinder, ...): the same specimen and procedure, one scene parameter changed.

  compare_boundaries.py OUT_DIR LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--at-strain EPS]

Per run, from history.csv and stages.csv (shear: the rows after the consolidation point):
  status, wall time, e at the end of consolidation, sigma3 error on the boundary (signed mean
  and largest over the shear rows), peak q and its strain, q at 5 %, the last row's eps_a, q and
  eps_v, the brittleness index I_B = max(q_w) / q_res - 1 of q_w, the mean q of the rows within
  0.5 % of axial strain of each row, and q_res, the mean q over the last 1 % (0 for a specimen
  that hardens to the end, ductile; growing with the drop after the peak, brittle; the means
  keep the rows caught mid-increment or in a breakage cascade from setting it); and the failure
  mode from the grains' cumulative rotations in the particle file nearest
  to a common axial strain (--at-strain; default the smallest final strain of the runs):
    rotation_top10_share   share of the total rotation carried by the 10 % most rotated grains
                           (0.1 if all rotate alike; towards 1 as rotation localises)
    band_thickness_ratio   smallest standard deviation of those grains' positions (principal
                           axes) over the specimen radius: small for a planar shear band,
                           about 0.5 or more for diffuse barrelling
    band_inclination_deg   angle of that plane to the horizontal (a Mohr-Coulomb band: 45 +
                           phi/2 degrees), given when the thickness ratio is below 0.3
Writes OUT_DIR/boundaries.csv, boundaries.md, boundaries_q_eps_a.png (q, each row's and its
mean over 1 % of strain, and eps_v against eps_a), boundaries_eta_D.png (stress-dilatancy: the
stress ratio eta = q/p' against the dilatancy D = -d eps_v/d eps_q, both over 1 % of axial
strain), boundaries_sigma3.png (sigma3 on the boundary over the applied one against eps_a) and
boundaries_rotation.png (cumulative rotation in a vertical slice through the axis, one panel per
run). Histories from before the column was renamed
(sigma3_membrane_Pa) are read too.
"""
import argparse
import base64
import csv
import math
import os
import re
import struct
import sys
import zlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import save, stress_dilatancy  # noqa: E402  (atomic PNG write; eta against D)
from accuracy_study import value_at  # noqa: E402


class InputError(Exception):
    pass


# Below this thickness ratio the most rotated grains lie in a plane (a shear band); above it
# they fill the specimen or its rim (barrelling) and the fitted plane means nothing.
PLANAR = 0.3
# The span of axial strain [-] over which the brittleness index averages q, for the peak (centred
# on each row) and for the residual strength (the last span of the test).
BRITTLENESS_WINDOW = 0.01


def read_csv(path):
    if not os.path.exists(path):
        raise InputError(f"{path}: missing")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def sigma3_boundary(row):
    return float(row["sigma3_boundary_Pa"] if "sigma3_boundary_Pa" in row else row["sigma3_membrane_Pa"])


def lateral_boundary(run_dir):
    with open(os.path.join(run_dir, "scene.prm")) as f:
        m = re.search(r"set lateral boundary\s*=\s*([^#\n]+)", f.read())
    return m.group(1).strip() if m else "?"


def vtu_arrays(path, names):
    """Named point-data arrays of a VTU file written by demfe (binary, zlib-compressed, UInt32
    headers) and its points, as numpy arrays."""
    with open(path) as f:
        text = f.read()
    out = {}
    for name in list(names) + ["Points"]:
        if name == "Points":
            m = re.search(r"<Points>\s*<DataArray[^>]*>\s*([A-Za-z0-9+/=]+)", text)
        else:
            # The base64 text right after the opening tag (VTK may add information keys after it).
            m = re.search(r"<DataArray[^>]*Name=\"" + name + r"\"[^>]*>\s*([A-Za-z0-9+/=]+)", text)
        if not m:
            raise InputError(f"{path}: no array {name}")
        data = m.group(1).strip()
        # Header: [blocks, block size, last block size, compressed sizes...] as UInt32, base64
        # encoded on its own, followed by the base64 of the compressed blocks.
        blocks = struct.unpack("<I", base64.b64decode(data[:8])[:4])[0]
        header_len = 4 * ((4 * (3 + blocks) + 2) // 3)
        header = struct.unpack(f"<{3 + blocks}I", base64.b64decode(data[:header_len]))
        raw = base64.b64decode(data[header_len:])
        pos, chunks = 0, []
        for size in header[3:]:
            chunks.append(zlib.decompress(raw[pos:pos + size]))
            pos += size
        values = np.frombuffer(b"".join(chunks), dtype="<f8")
        out[name] = values.reshape(-1, 3) if values.size % 3 == 0 and name in ("Points", "cumulative_rotation") \
            else values
    return out


def particle_file_at(run_dir, history, eps):
    """The particle file whose time is nearest to the history row at axial strain eps."""
    rows = [r for r in history if float(r["eps_a"]) <= eps + 1e-12]
    t = float(rows[-1]["time_s"]) if rows else 0.0
    with open(os.path.join(run_dir, "particles.pvd")) as f:
        sets = re.findall(r"timestep=\"([^\"]+)\"[^>]*file=\"([^\"]+)\"", f.read())
    if not sets:
        raise InputError(f"{run_dir}/particles.pvd: no data sets")
    time, name = min(((float(ts), fn) for ts, fn in sets), key=lambda s: abs(s[0] - t))
    eps_file = float(min(history, key=lambda r: abs(float(r["time_s"]) - time))["eps_a"])
    return os.path.join(run_dir, name), eps_file


def rotation_mode(points, rotation, radius):
    mag = np.linalg.norm(rotation, axis=1)
    k = max(3, len(mag) // 10)
    top = np.argsort(mag)[-k:]
    share = mag[top].sum() / mag.sum() if mag.sum() > 0 else float("nan")
    x = points[top] - points[top].mean(axis=0)
    w, v = np.linalg.eigh(np.cov(x.T))
    normal = v[:, 0]
    thickness = math.sqrt(max(w[0], 0.0)) / radius
    inclination = math.degrees(math.acos(min(1.0, abs(normal[2]))))  # plane's angle to the horizontal
    return share, thickness, inclination


def analyse(label, run_dir):
    history = read_csv(os.path.join(run_dir, "history.csv"))
    stages = read_csv(os.path.join(run_dir, "stages.csv"))
    if "q_Pa" not in history[0]:
        raise InputError(f"{run_dir}: not a triaxial run (no q_Pa)")
    summary = os.path.join(run_dir, "summary.json")
    status = "?"
    if os.path.exists(summary):
        import json
        with open(summary) as f:
            s = json.load(f)
        status = s.get("status", "?")
        if status == "failed":
            m = re.search(r"(stability guard: [^:(]*? at step \d+|[^:;(]*)", s.get("error", ""))
            status = "failed: " + (m.group(1) if m else "")
    consolidated = int(float(stages[0]["step"])) if stages else None
    shear = [r for r in history if consolidated is not None and int(float(r["step"])) > consolidated]
    res = {"label": label, "boundary": lateral_boundary(run_dir), "status": status,
           "wall_s": float(history[-1]["wall_s"]), "e_consolidated": float(stages[0]["e"]) if stages else None,
           "history": history, "shear": shear, "dir": run_dir}
    if shear:
        q = [float(r["q_Pa"]) for r in shear]
        k = max(range(len(q)), key=q.__getitem__)
        err = [sigma3_boundary(r) / float(r["sigma3_Pa"]) - 1.0 for r in shear]
        q5 = value_at(shear, "eps_a", "q_Pa", 0.05)
        eps = [float(r["eps_a"]) for r in shear]
        q_window = [np.mean([qj for qj, ej in zip(q, eps) if abs(ej - ei) <= 0.5 * BRITTLENESS_WINDOW])
                    for ei in eps]
        q_res = np.mean([qj for qj, ej in zip(q, eps) if ej >= eps[-1] - BRITTLENESS_WINDOW])
        res.update({"s3_mean": sum(err) / len(err), "s3_max": max(err, key=abs), "q_peak": q[k],
                    "eps_peak": eps[k], "q5": q5, "eps_end": eps[-1], "q_end": q[-1],
                    "eps_v_end": float(shear[-1]["eps_v"]), "brittleness": float(max(q_window) / q_res - 1.0),
                    "q_window": q_window})
    return res


def fmt(v, spec, scale=1.0, unit=""):
    return "" if v is None else format(scale * v, spec) + unit


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    ap.add_argument("--at-strain", type=float, help="axial strain of the rotation comparison [-]")
    a = ap.parse_args(argv)
    runs = []
    for spec in a.runs:
        if "=" not in spec:
            raise InputError(f"'{spec}': expected LABEL=RUN_DIR")
        label, d = spec.split("=", 1)
        runs.append(analyse(label, d))
    sheared = [r for r in runs if r["shear"]]
    eps_cmp = a.at_strain if a.at_strain is not None else min((r["eps_end"] for r in sheared), default=0.0)
    radius = None
    for r in sheared:
        path, r["eps_rot"] = particle_file_at(r["dir"], r["history"], eps_cmp)
        arrays = vtu_arrays(path, ["cumulative_rotation", "radius"])
        grains = np.ones(len(arrays["radius"]), dtype=bool)
        if r["boundary"] == "bonded-ball membrane":  # its balls are in the particle file too
            grains = vtu_arrays(path, ["membrane_ball"])["membrane_ball"] == 0.0
        r["points"], r["rotation"], r["radii"] = (arrays["Points"][grains], arrays["cumulative_rotation"][grains],
                                                  arrays["radius"][grains])
        radius = float(np.max(np.hypot(r["points"][:, 0], r["points"][:, 1])))
        r["share"], r["thickness"], r["inclination"] = rotation_mode(r["points"], r["rotation"], radius)
    os.makedirs(a.out, exist_ok=True)
    keys = ["label", "boundary", "status", "wall_s", "e_consolidated", "s3_mean", "s3_max", "q_peak", "eps_peak",
            "q5", "eps_end", "q_end", "eps_v_end", "brittleness", "eps_rot", "share", "thickness", "inclination"]
    with open(os.path.join(a.out, "boundaries.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in runs:
            w.writerow(["" if r.get(k) is None else r.get(k) for k in keys])
    with open(os.path.join(a.out, "boundaries.md"), "w") as f:
        f.write("| | " + " | ".join(r["label"] for r in runs) + " |\n|---|" + "---|" * len(runs) + "\n")
        lines = [("lateral boundary", lambda r: r["boundary"]), ("status", lambda r: r["status"]),
                 ("wall time [s]", lambda r: fmt(r["wall_s"], ".0f")),
                 ("e at the end of consolidation", lambda r: fmt(r.get("e_consolidated"), ".4f")),
                 ("σ3 error in shear, mean / largest", lambda r: (fmt(r.get("s3_mean"), "+.1f", 100) + " / " +
                                                                  fmt(r.get("s3_max"), "+.1f", 100) + " %")
                  if r.get("s3_mean") is not None else ""),
                 ("peak q [MPa] (at ε_a)", lambda r: (fmt(r.get("q_peak"), ".3f", 1e-6) + " (" +
                                                      fmt(r.get("eps_peak"), ".1f", 100) + " %)")
                  if r.get("q_peak") is not None else ""),
                 ("q at 5 % [MPa]", lambda r: fmt(r.get("q5"), ".3f", 1e-6)),
                 ("last row: ε_a, q [MPa], ε_v", lambda r: (fmt(r.get("eps_end"), ".1f", 100, " %") + ", " +
                                                            fmt(r.get("q_end"), ".3f", 1e-6) + ", " +
                                                            fmt(r.get("eps_v_end"), "+.2f", 100, " %"))
                  if r.get("eps_end") is not None else ""),
                 ("brittleness (q over 1 % of ε_a: largest / last − 1)", lambda r: fmt(r.get("brittleness"), ".2f")),
                 ("rotations at ε_a", lambda r: fmt(r.get("eps_rot"), ".1f", 100, " %")),
                 ("share of rotation in the top 10 % of grains", lambda r: fmt(r.get("share"), ".2f")),
                 ("their thickness / radius, plane's inclination",
                  lambda r: (fmt(r.get("thickness"), ".2f") + ", " +
                             (fmt(r.get("inclination"), ".0f", 1, "°") if r["thickness"] < PLANAR else "not planar"))
                  if r.get("thickness") is not None else "")]
        for name, get in lines:
            f.write(f"| {name} | " + " | ".join(get(r) for r in runs) + " |\n")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for r in sheared:
        e = [100 * float(x["eps_a"]) for x in r["shear"]]
        line, = ax[0].plot(e, [q * 1e-6 for q in r["q_window"]], label=r["label"])
        ax[0].plot(e, [float(x["q_Pa"]) * 1e-6 for x in r["shear"]], color=line.get_color(), lw=0.5, alpha=0.35)
        ax[1].plot(e, [100 * float(x["eps_v"]) for x in r["shear"]], label=r["label"])
    ax[0].set_ylabel("q [MPa]")
    ax[0].set_title("bold: mean over 1 % of eps_a; faint: each history row", fontsize=8)
    ax[1].set_ylabel("eps_v [%] (compression > 0)")
    for axis in ax:
        axis.set_xlabel("axial strain eps_a [%]")
        axis.grid(True)
        axis.legend(fontsize=8)
    save(fig, os.path.join(a.out, "boundaries_q_eps_a.png"))
    fig, ax = plt.subplots()
    for r in sheared:
        d, eta = stress_dilatancy(r["shear"], BRITTLENESS_WINDOW)
        ax.plot(d, eta, marker=".", ms=3, lw=0.8, label=r["label"])
    ax.axvline(0.0, color="grey", lw=0.7)
    ax.set_xlabel("dilatancy D = -d eps_v / d eps_q over 1 % of eps_a [-]")
    ax.set_ylabel("stress ratio eta = q / p' [-]")
    ax.grid(True)
    ax.legend(fontsize=8)
    save(fig, os.path.join(a.out, "boundaries_eta_D.png"))
    fig, ax = plt.subplots()
    for r in sheared:
        ax.plot([100 * float(x["eps_a"]) for x in r["shear"]],
                [100 * (sigma3_boundary(x) / float(x["sigma3_Pa"]) - 1.0) for x in r["shear"]], label=r["label"])
    for band in (-2, -1, 1, 2):
        ax.axhline(band, color="grey", lw=0.7, ls=":" if abs(band) == 1 else "--")
    ax.set_xlabel("axial strain eps_a [%]")
    ax.set_ylabel("sigma3 on the boundary / applied - 1 [%]")
    ax.grid(True)
    ax.legend(fontsize=8)
    save(fig, os.path.join(a.out, "boundaries_sigma3.png"))
    if sheared:
        fig, ax = plt.subplots(1, len(sheared), figsize=(3.2 * len(sheared), 5.5), squeeze=False)
        vmax = max(float(np.percentile(np.linalg.norm(r["rotation"], axis=1), 99)) for r in sheared)
        for axis, r in zip(ax[0], sheared):
            p, rot = r["points"], np.linalg.norm(r["rotation"], axis=1)
            dmax = 2.0 * float(np.max(r["radii"]))
            s = np.abs(p[:, 1]) < dmax
            sc = axis.scatter(p[s, 0] * 1e3, p[s, 2] * 1e3, c=rot[s], s=6, cmap="viridis", vmin=0, vmax=vmax)
            axis.set_aspect("equal")
            axis.set_title(f"{r['label']}\neps_a = {100 * r['eps_rot']:.1f} %", fontsize=9)
            axis.set_xlabel("x [mm]")
        ax[0][0].set_ylabel("z [mm]")
        fig.colorbar(sc, ax=ax[0].tolist(), label="cumulative rotation [rad]")
        fig.savefig(os.path.join(a.out, "boundaries_rotation.png"), dpi=110)
        plt.close(fig)
    for r in runs:
        print(f"{r['label']}: {r['boundary']}, {r['status']}, {r['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except InputError as err:
        print(f"compare_boundaries.py: error: {err}", file=sys.stderr)
        sys.exit(2)
