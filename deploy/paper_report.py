#!/usr/bin/python3
"""Prints conelab's paper-classical sweep and cone/turntable comparison next to the paper's
figures (Q. Yang et al. 2023: Fig. 8, Fig. 11, Table 3).

usage: paper_report.py SWEEP_JSON COMPARE_JSON
"""
import json
import sys

# Table 3: S(conical) - S(turntable) [dB], (roll, pitch).
PAPER_TABLE3 = {0.1: (-0.0130, 0.0002), 0.6: (0.0154, 0.0029), 1.0: (0.0231, -0.0055),
                1.6: (0.0321, -0.010), 2.0: (0.0750, -0.0080), 2.6: (0.0782, 0.0585),
                3.0: (0.1277, 0.0229), 3.6: (0.1733, 0.0375), 4.0: (0.2596, 0.0670)}
# Fig. 8 / section 4: what the sensitivity curve should show.
PAPER_FIG8 = {0.1: "~0 dB", 0.5: "> -0.18 dB (>98 %)", 0.6: "~0 dB", 3.4: "< -4 dB (<63 %)",
              4.0: "~ -6 dB (50 %)"}


def main():
    sweep = json.load(open(sys.argv[1]))["points"]
    compare = {p["freq_hz"]: p for p in json.load(open(sys.argv[2]))["points"]}
    print("Tilt sensitivity of bw-vg500 under the classical cone (paper-classical, mean of "
          "the replicates)")
    print(f"{'f Hz':>5} {'cone°':>6} {'S roll dB':>10} {'±std':>8} {'S pitch dB':>11} "
          f"{'phase°':>8} {'drift %/s':>10}   paper (Fig. 8 / 11)")
    for p in sweep:
        f = round(p["freq_hz"], 3)
        roll, pitch = p["axes"]["roll"], p["axes"]["pitch"]
        note = PAPER_FIG8.get(f, "")
        if f == 4.0:
            note += ", drift ~0.1 %/s"
        print(f"{f:5.1f} {p['cone_angle_deg']:6.2f} {roll['sensitivity_db']:10.4f} "
              f"{roll['sensitivity_db_std']:8.1e} {pitch['sensitivity_db']:11.4f} "
              f"{roll['phase_deg']:8.1f} {roll['relative_drift_pct_s']:10.4f}   {note}")
    print()
    print("Conical minus turntable sensitivity [dB] (Table 3)")
    print(f"{'f Hz':>5} {'roll':>9} {'pitch':>9}   {'paper roll':>10} {'paper pitch':>11}")
    worst = 0.0
    for f, (paper_roll, paper_pitch) in PAPER_TABLE3.items():
        c = compare.get(f)
        if c is None:
            continue
        worst = max(worst, abs(c["roll_deviation_db"]), abs(c["pitch_deviation_db"]))
        print(f"{f:5.1f} {c['roll_deviation_db']:9.4f} {c['pitch_deviation_db']:9.4f}   "
              f"{paper_roll:10.4f} {paper_pitch:11.4f}")
    print(f"largest deviation {worst:.4f} dB (paper: < 0.26 dB)")


if __name__ == "__main__":
    main()
