#!/usr/bin/python3
"""Submits a classical-cone campaign to a rig server and plots the inclinometer's tilt
sensitivity against frequency (the paper's Fig. 8).

    PYTHONPATH=build/python /usr/bin/python3 clients/python/examples/sensitivity_curve.py \
        --server 127.0.0.1:50051 --out sensitivity.png
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from conelab_client import RigClient  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default="127.0.0.1:50051")
    parser.add_argument("--replicates", type=int, default=2)
    parser.add_argument("--out", default="sensitivity.png")
    args = parser.parse_args()

    rig = RigClient(args.server)
    freqs = [0.1, 0.3, 0.5, 0.8, 1.0, 1.5, 2.0, 2.5, 3.0, 3.4, 4.0]
    campaign_id = rig.submit(preset="paper-classical", replicates=args.replicates, freqs=freqs,
                             pacing="fast")
    print("submitted", campaign_id)
    final = rig.wait(campaign_id)
    print("campaign", final["state"])
    points = rig.results(campaign_id)

    f = [p["freq_hz"] for p in points]
    plt.figure(figsize=(7, 4))
    for axis, style in (("roll", "o-"), ("pitch", "s--")):
        s = [p["axes"][axis]["sensitivity_db"] for p in points]
        e = [p["axes"][axis]["sensitivity_db_std"] for p in points]
        plt.errorbar(f, s, yerr=e, fmt=style, capsize=3, label=axis)
    plt.axhline(-4, color="grey", lw=0.5)
    plt.axhline(-6, color="grey", lw=0.5)
    plt.xlabel("frequency [Hz]")
    plt.ylabel("tilt sensitivity S [dB]")
    plt.title("Classical cone, bw-vg500 (%s)" % campaign_id[:12])
    plt.grid(alpha=0.3)
    plt.legend()
    plt.tight_layout()
    plt.savefig(args.out, dpi=110)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
