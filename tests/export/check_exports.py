"""Checks `omma export` with the readers of the formats it writes.

    check_exports.py mrcal|kalibr|cli OMMA FIXTURE

FIXTURE (omma_export_fixture) writes a small calibration and omma's own
projections of rig points through it (reference.json); OMMA exports the
calibration, and:

  mrcal   Debian's python3-mrcal loads every .cameramodel and projects the
          rig points (mrcal.transform_point_rt with the extrinsics, then
          mrcal.project) to within 1e-6 px of omma;
  kalibr  python3-yaml parses the camchain: every calibrated eye is there,
          T_cn_cnm1 composes back to omma's relative poses, and the radtan
          model projects within the refit bound the file states;
  cli     bad input fails with one line naming the problem.

Exits 77 (ctest: skipped) when the Python module a check needs is missing.
"""

import json
import os
import subprocess
import sys
import tempfile

SKIP = 77

# mrcal's projection against omma's: the same formulas in double precision.
MRCAL_TOLERANCE_PX = 1e-6
# Kalibr's chain composed back against omma's relative poses: round-off of
# products of up to 18 matrices, in metres.
CHAIN_ROTATION_TOLERANCE = 1e-12
CHAIN_TRANSLATION_TOLERANCE_M = 1e-12
# The radtan projection against omma's, beyond the per-eye refit bound the
# camchain states (omma_radtan_refit_max_px): the bound is a maximum over
# a sample of the disc, the reference points lie elsewhere.
RADTAN_SLACK_PX = 1e-6


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def run_omma(omma, *args):
    return subprocess.run([omma, *args], capture_output=True, text=True)


def export(omma, work, fmt, out):
    result = run_omma(omma, "export", "--calib", os.path.join(work, "calib.json"),
                      "--format", fmt, "--out", out)
    if result.returncode != 0:
        fail(f"omma export --format {fmt}: {result.stderr.strip()}")
    return result.stdout


def check_skipped_listed(stdout, reference):
    for eye in reference["skipped_eyes"]:
        if f"eye {eye}: not calibrated" not in stdout:
            fail(f"stdout does not list skipped eye {eye}:\n{stdout}")


def check_mrcal(omma, work, reference):
    try:
        import mrcal
        import numpy as np
    except ImportError as e:
        print(f"skipped: python3-mrcal is not installed ({e})")
        sys.exit(SKIP)
    folder = os.path.join(work, "mrcal")
    stdout = export(omma, work, "mrcal", folder)
    check_skipped_listed(stdout, reference)
    files = sorted(f for f in os.listdir(folder) if not f.startswith("."))  # not the marker
    expected = [f"eye_{e['id']:03d}.cameramodel" for e in reference["eyes"]]
    if files != expected:
        fail(f"mrcal files {files}, expected {expected}")
    worst = 0.0
    for eye in reference["eyes"]:
        model = mrcal.cameramodel(os.path.join(folder, f"eye_{eye['id']:03d}.cameramodel"))
        lensmodel, intrinsics = model.intrinsics()
        if lensmodel != "LENSMODEL_OPENCV5":
            fail(f"eye {eye['id']}: lens model {lensmodel}")
        points = np.array(eye["points_rig_mm"])
        in_eye = mrcal.transform_point_rt(model.extrinsics_rt_fromref(), points)
        pixels = mrcal.project(in_eye, lensmodel, intrinsics)
        error = np.abs(pixels - np.array(eye["pixels"])).max()
        worst = max(worst, error)
        if error > MRCAL_TOLERANCE_PX:
            fail(f"eye {eye['id']}: mrcal projects {error:.3g} px off omma")
        # The reference is the rig frame: identity for every model means the
        # pose is eye_from_rig itself.
        Rt = mrcal.Rt_from_rt(model.extrinsics_rt_fromref())
        if np.abs(Rt[:3, :] - np.array(eye["eye_from_rig"])[:3, :3]).max() > 1e-12:
            fail(f"eye {eye['id']}: extrinsics rotation is not eye_from_rig")
        if model.valid_intrinsics_region() is None:
            fail(f"eye {eye['id']}: no valid_intrinsics_region")
    print(f"mrcal: {len(files)} models, worst projection difference {worst:.2e} px")


def radtan_project(intrinsics, coefficients, point):
    """Kalibr's pinhole-radtan (OpenCV's model without k3)."""
    fu, fv, pu, pv = intrinsics
    k1, k2, r1, r2 = coefficients
    x, y = point[0] / point[2], point[1] / point[2]
    rr = x * x + y * y
    radial = 1 + k1 * rr + k2 * rr * rr
    xd = x * radial + 2 * r1 * x * y + r2 * (rr + 2 * x * x)
    yd = y * radial + r1 * (rr + 2 * y * y) + 2 * r2 * x * y
    return fu * xd + pu, fv * yd + pv


def check_kalibr(omma, work, reference):
    try:
        import numpy as np
        import yaml
    except ImportError as e:
        print(f"skipped: python3-yaml (or numpy) is not installed ({e})")
        sys.exit(SKIP)
    path = os.path.join(work, "camchain.yaml")
    stdout = export(omma, work, "kalibr", path)
    check_skipped_listed(stdout, reference)
    with open(path) as f:
        chain = yaml.safe_load(f)
    eyes = reference["eyes"]
    names = [f"cam{n}" for n in range(len(eyes))]
    if sorted(chain) != sorted(names):
        fail(f"cameras {sorted(chain)}, expected {names}")
    # cam_n_from_cam0, composed along the chain, against omma's
    # eye_from_rig(n) * eye_from_rig(0)^-1 (mm -> m).
    first = np.array(eyes[0]["eye_from_rig"])
    composed = np.eye(4)
    worst_projection = 0.0
    for n, eye in enumerate(eyes):
        cam = chain[names[n]]
        if cam["omma_eye_id"] != eye["id"]:
            fail(f"{names[n]} is eye {cam['omma_eye_id']}, expected {eye['id']}")
        for key, value in (("camera_model", "pinhole"), ("distortion_model", "radtan")):
            if cam[key] != value:
                fail(f"{names[n]}.{key} = {cam[key]}")
        if len(cam["distortion_coeffs"]) != 4 or len(cam["intrinsics"]) != 4:
            fail(f"{names[n]}: expected 4 intrinsics and 4 radtan coefficients")
        if n == 0:
            if "T_cn_cnm1" in cam:
                fail("cam0 has a T_cn_cnm1")
        else:
            composed = np.array(cam["T_cn_cnm1"], dtype=float) @ composed
            expected = np.array(eye["eye_from_rig"]) @ np.linalg.inv(first)
            expected[:3, 3] *= 1e-3
            if np.abs(composed[:3, :3] - expected[:3, :3]).max() > CHAIN_ROTATION_TOLERANCE:
                fail(f"{names[n]}: the chain's rotation is off omma's")
            if np.abs(composed[:3, 3] - expected[:3, 3]).max() > CHAIN_TRANSLATION_TOLERANCE_M:
                fail(f"{names[n]}: the chain's translation (m) is off omma's: "
                     f"{composed[:3, 3]} vs {expected[:3, 3]}")
        bound = cam["omma_radtan_refit_max_px"]
        to_eye = np.array(eye["eye_from_rig"])
        for point, pixel in zip(eye["points_rig_mm"], eye["pixels"]):
            in_eye = to_eye[:3, :3] @ np.array(point) + to_eye[:3, 3]
            u, v = radtan_project(cam["intrinsics"], cam["distortion_coeffs"], in_eye)
            error = float(np.hypot(u - pixel[0], v - pixel[1]))
            worst_projection = max(worst_projection, error)
            if error > bound + RADTAN_SLACK_PX:
                fail(f"{names[n]}: radtan projects {error:.3g} px off omma, "
                     f"beyond its stated {bound:.3g} px")
    print(f"kalibr: {len(names)} cameras, chain composes to omma's poses, "
          f"worst radtan projection difference {worst_projection:.2e} px")


def expect_failure(omma, args, *parts):
    result = run_omma(omma, *args)
    lines = result.stderr.strip().splitlines()
    if result.returncode == 0:
        fail(f"omma {' '.join(args)} succeeded")
    if len(lines) != 1 or not all(p in lines[0] for p in parts):
        fail(f"omma {' '.join(args)}: expected one line with {parts}, got {result.stderr!r}")


def check_cli(omma, work, reference):
    calib = os.path.join(work, "calib.json")
    out = os.path.join(work, "out.yaml")
    expect_failure(omma, ["export", "--calib", calib, "--format", "opencv",
                          "--out", calib], "is an input of this command")
    expect_failure(omma, ["export", "--calib", calib, "--format", "colmap",
                          "--out", out], "colmap", "opencv, kalibr, mrcal")
    reference_json = os.path.join(work, "reference.json")
    expect_failure(omma, ["export", "--calib", reference_json, "--format",
                          "opencv", "--out", out], reference_json, "format")
    expect_failure(omma, ["export", "--calib", calib, "--out", out], "--format")
    if os.path.exists(out):
        fail("a failed export left " + out)
    help_text = run_omma(omma, "export", "--help").stdout
    for word in ("opencv", "kalibr", "mrcal", "--kalibr_max_refit_px", "upright"):
        if word not in help_text:
            fail(f"omma export --help does not mention {word}")
    stdout = export(omma, work, "opencv", out)
    check_skipped_listed(stdout, reference)
    print("cli: bad input gives one line; opencv export lists the skipped eyes")


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("mrcal", "kalibr", "cli"):
        print(__doc__, file=sys.stderr)
        return 2
    check, omma, fixture = sys.argv[1:]
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([fixture, work], check=True)
        with open(os.path.join(work, "reference.json")) as f:
            reference = json.load(f)
        {"mrcal": check_mrcal, "kalibr": check_kalibr, "cli": check_cli}[check](
            omma, work, reference)
    return 0


if __name__ == "__main__":
    sys.exit(main())
