"""The figure of docs/campaigns.md's worked example: the rows of `campaigns/w_t_margin.toml`
(`smm campaign campaigns/w_t_margin.toml -o rows.parquet`) drawn as the smallest task
manipulability against its margin, and the largest position error against the circle's centre.

    .venv/bin/python scripts/campaign_figure.py rows.parquet docs/figures/campaign_w_t_margin.png

Needs pandas, pyarrow (crates/pydq/tests/requirements.txt) and matplotlib
(scripts/reproduce-requirements.txt).
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402


def main(rows_path, out):
    rows = pd.read_parquet(rows_path)
    done = rows[rows["outcome"] == "completed"]
    h = done["control.tracker.allocation.barriers.w_T.condition.h_min"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ax[0].loglog(h, done["barrier_min.w_T"], ".", label="runs")
    line = np.array([h.min(), h.max()])
    ax[0].loglog(line, line, "k--", lw=1, label="$w_T = h_{min}$")
    ax[0].set_xlabel("margin $h_{min}$ of the $w_T$ barrier")
    ax[0].set_ylabel("smallest $w_T$ of the run")
    ax[0].legend()
    dz = done["control.end_effector_reference.center[2]"] + 0.08
    s = ax[1].scatter(100 * dz, 100 * done["position_error_max"], c=np.log10(h), s=12)
    ax[1].set_xlabel("circle centre's z offset from Table 5.12's [cm]")
    ax[1].set_ylabel("largest position error [cm]")
    fig.colorbar(s, ax=ax[1], label="$\\log_{10} h_{min}$")
    fig.suptitle(f"{len(done)} of {len(rows)} runs of tracking_cbf (10 s) completed")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:3])
