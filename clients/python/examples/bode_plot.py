#!/usr/bin/python3
"""Submits a campaign to a rig server, waits for it and draws the inclinometer's Bode plot.

Two panels over a log frequency axis: the tilt sensitivity S = 20 lg(A_sensor/A_platform) [dB]
and the phase phi_sensor - phi_platform [deg], roll and pitch as separate series, each point the
mean of the replicates with +- 1 sigma error bars (their sample std; none with one replicate),
and with paper-classical the paper's own figures (Fig. 8) as labelled markers.

    PYTHONPATH=build/python /usr/bin/python3 clients/python/examples/bode_plot.py \\
        --server 127.0.0.1:50051 --preset paper-classical --replicates 5 --out bode.png

Exit status 0 once the PNG is written, 1 if the campaign did not finish or the server refused
(2 for bad input: an unknown preset, a frequency the preset does not have).
"""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from conelab_client import RigClient, RigError  # noqa: E402

# Q. Yang et al. 2023 (doi 10.24425/mms.2023.144398), Fig. 8 (classical cone, BW-VG500), as
# its text states the curve (section 4.1 and the conclusions): S "basically consistent" with the
# platform (~0 dB) from 0.1 to 0.6 Hz, "more than 98 %" up to 0.5 Hz, attenuation beyond 4 dB
# ("less than 63 %") at 3.4 Hz, and 6 dB ("only 50 %") at 4 Hz. The curve itself is not
# tabulated. The paper defines no phase: there is nothing of its own to draw in that panel.
PAPER_FIG8_DB = [(0.1, 0.0), (0.6, 0.0), (4.0, -6.0)]         # values (f Hz, S dB)
PAPER_FIG8_ABOVE_DB = [(0.5, 20 * math.log10(0.98))]          # S above this (> 98 %)
PAPER_FIG8_BELOW_DB = [(3.4, -4.0)]                           # S below this (< 63 %)

DEFAULT_FREQS = "0.1,0.2,0.3,0.5,0.6,0.8,1,1.5,2,2.5,3,3.4,4"
BAD_INPUT = {"INVALID_ARGUMENT", "OUT_OF_RANGE", "NOT_FOUND", "FAILED_PRECONDITION",
             "ALREADY_EXISTS"}


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default=os.environ.get("CONELAB_SERVER", "127.0.0.1:50051"),
                        help="the rig server HOST:PORT (default $CONELAB_SERVER, else "
                             "127.0.0.1:50051)")
    parser.add_argument("--preset", default="paper-classical",
                        help="the campaign preset (default paper-classical)")
    parser.add_argument("--replicates", type=int, default=5,
                        help="replicates of every point, 1-100 (default 5, as the paper)")
    parser.add_argument("--freqs", default=DEFAULT_FREQS,
                        help="comma-separated frequencies [Hz] of the preset to run, or 'all' "
                             f"(default {DEFAULT_FREQS})")
    parser.add_argument("--pacing", choices=("fast", "realtime"), default="fast",
                        help="fast (default): as fast as the twin goes; realtime: wall clock")
    parser.add_argument("--out", default="bode.png", help="the PNG to write (default bode.png)")
    args = parser.parse_args(argv)
    if args.freqs == "all":
        args.freqs = []
    else:
        try:
            args.freqs = [float(f) for f in args.freqs.split(",")]
        except ValueError:
            parser.error(f"--freqs: comma-separated numbers in Hz or 'all', got {args.freqs!r}")
    return args


def series(points, axis, key):
    """(frequencies, means, stds) of one axis and quantity over the points that measured that
    axis, in frequency order; the std is 0 where there was a single replicate."""
    measured = [p["axes"][axis] for p in points if axis in p["axes"]]
    rows = sorted((a["freq_hz"], a[key], a[key + "_std"] if a["replicates"] > 1 else 0.0)
                  for a in measured)
    return [r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows]


def plot(points, title, out, with_paper, rig_id):
    """Draws the two panels and writes the PNG."""
    fig, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.2))
    for axis, style in (("roll", dict(fmt="o-", color="C0")),
                        ("pitch", dict(fmt="s--", color="C1", mfc="none"))):
        f, s, s_std = series(points, axis, "sensitivity_db")
        if f:
            mag.errorbar(f, s, yerr=s_std, capsize=3, ms=4, label=f"{axis}, {rig_id}", **style)
        f, ph, ph_std = series(points, axis, "phase_deg")
        if f:
            phase.errorbar(f, ph, yerr=ph_std, capsize=3, ms=4, label=f"{axis}, {rig_id}",
                           **style)
    if with_paper:
        mag.plot(*zip(*PAPER_FIG8_DB), "k*", ms=11, ls="none",
                 label="paper, Fig. 8 (as §4.1 and §5 state it: ≈ 0 dB, −6 dB)")
        mag.plot(*zip(*PAPER_FIG8_ABOVE_DB), "k^", ms=8, mfc="none", ls="none",
                 label="paper, Fig. 8 bound: S above ▲ / below ▼")
        mag.plot(*zip(*PAPER_FIG8_BELOW_DB), "kv", ms=8, mfc="none", ls="none")
        phase.text(0.02, 0.05, "the paper reports no phase", transform=phase.transAxes,
                   fontsize=8, color="grey")
    mag.set_xscale("log")
    lo, hi = mag.get_xlim()
    ticks = [f for f in (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 4, 10, 20, 50, 100)
             if lo <= f <= hi]
    mag.set_xticks(ticks, [f"{f:g}" for f in ticks])   # plain numbers, not powers of ten
    mag.minorticks_off()
    mag.set_ylabel("tilt sensitivity S [dB]")
    mag.set_title("magnitude: S = 20·lg(A_sensor / A_platform)", fontsize=10)
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    phase.set_title("phase: φ_sensor − φ_platform (negative: the sensor lags)", fontsize=10)
    for ax in (mag, phase):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="lower left" if ax is mag else "upper right")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv=None):
    args = parse_args(argv)
    with RigClient(args.server) as rig:
        try:
            campaign_id = rig.submit(preset=args.preset, replicates=args.replicates,
                                     freqs=args.freqs, pacing=args.pacing)
            print("submitted", campaign_id)
            final = rig.wait(campaign_id)
            print("campaign", final["state"])
            if final["state"] != "finished":
                print(f"bode_plot: campaign {campaign_id} ended {final['state']}: "
                      f"{final['message']}", file=sys.stderr)
                return 1
            points = rig.results(campaign_id)
        except RigError as e:
            print(f"bode_plot: {e.code}: {e}", file=sys.stderr)
            return 2 if e.code in BAD_INPUT else 1
    replicates = max(a["replicates"] for p in points for a in p["axes"].values())
    spread = "± 1σ over the replicates" if replicates > 1 else "one replicate: no σ"
    title = (f"{args.preset}, {campaign_id[:12]}: {replicates} replicate"
             f"{'s' if replicates > 1 else ''} ({spread})")
    plot(points, title, args.out, args.preset == "paper-classical", final["rig_id"])
    print("wrote", args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
