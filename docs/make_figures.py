"""The figure gallery of docs/figures.md: every kind of figure the command line writes, made by
the very commands the page lists (``regshock ... --plot docs/img/fig_*.png``).

    python docs/make_figures.py          # writes docs/img/fig_*.png, prints each command
"""
from __future__ import annotations

import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from regshock_net.cli import main  # noqa: E402

RIG, CAR = "models/mmr_rig_velocity.yaml", "models/quarter_car_2dof.yaml"
ROAD_CAR = "models/quarter_car_2dof_mmr.yaml"
COMMANDS = {
    "fig_simulate.png": f"simulate {RIG} --t-end 3 --plot docs/img/fig_simulate.png --dpi 110",
    "fig_bode.png": f"mobility {CAR} --port body --plot docs/img/fig_bode.png --dpi 110",
    "fig_transfer_accel.png": f"transfer {CAR} --input road --output body.a --range 0.1,50 "
                              f"--plot docs/img/fig_transfer_accel.png --dpi 110",
    "fig_sweep_line.png": f"sweep {RIG} --grid c_e=1:20:12 --metric load.mean_power --metric shaft.mean_power "
                          f"--workers 1 --plot docs/img/fig_sweep_line.png --dpi 110",
    "fig_sweep_heat.png": f"sweep {RIG} --grid c_e=1:20:8 --grid J_g=0.1:5:6 --metric load.mean_power "
                          f"--metric rectifier.forward.on_fraction --workers 1 --plot docs/img/fig_sweep_heat.png "
                          f"--dpi 110",
    "fig_sweep_scatter.png": f"sweep {RIG} --random 30 --range c_e=1:20 --range J_g=0.1:5 --metric "
                             f"load.mean_power --workers 1 --plot docs/img/fig_sweep_scatter.png --dpi 110",
    "fig_sweep_matrix.png": f"sweep {RIG} --grid c_e=1,5,10 --grid J_g=0.1,1,3 --grid W=0.5,1 --metric "
                            f"load.mean_power --workers 1 --plot docs/img/fig_sweep_matrix.png --dpi 110",
    "fig_bode_db.png": f"transfer {CAR} --input road --output body.a --range 0.1,50 --db "
                       f"--plot docs/img/fig_bode_db.png --dpi 110",
    "fig_road_run.png": f"simulate {ROAD_CAR} --t-end 30 --average-from 5 --plot docs/img/fig_road_run.png --dpi 110",
    "fig_sweep_road.png": f"sweep {ROAD_CAR} --grid c_e=200:800:4 --metric electrical.mean_power --t-end 20 "
                          f"--average-from 5 --workers 1 --plot docs/img/fig_sweep_road.png --dpi 110",
}


def run(command: str) -> int:
    """Run one gallery command from the repository's folder, quietly (its stdout is dropped)."""
    import contextlib
    import io
    import os
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            return main(shlex.split(command))
    finally:
        os.chdir(here)


if __name__ == "__main__":
    (ROOT / "docs" / "img").mkdir(exist_ok=True)
    for name, command in COMMANDS.items():
        code = run(command)
        print(f"regshock {command}   -> exit {code}")
        if code:
            sys.exit(code)
