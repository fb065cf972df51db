"""Mutated netlists fail only with typed errors (one line each), never with a raw exception."""
from __future__ import annotations

import copy
import random
from pathlib import Path

import pytest
import yaml

import regshock_net as rn

from helpers import MODELS
BAD_VALUES = [None, [], {}, "x", "-1", "0", 0, -3, "1 kg", "1e400", "nan", "a+", "__import__", [1, 2],
              {"a": 1}, True, "1/0", "sqrt(-1)", "log(0)", "2**100", "ground", ["ground", "ground"]]


def mutations(seed: int, n: int):
    rng = random.Random(seed)
    bases = [yaml.safe_load((MODELS / m).read_text()) for m in
             ("mmr_rig_torque.yaml", "quarter_car_2dof.yaml", "rectifier_bridge.yaml")]
    for _ in range(n):
        d = copy.deepcopy(rng.choice(bases))
        for _ in range(rng.randint(1, 2)):
            el = rng.choice(d["elements"])
            key = rng.choice(list(el))
            if key == "waveform" and rng.random() < 0.5:
                el["waveform"][rng.choice(list(el["waveform"]))] = rng.choice(BAD_VALUES)
            else:
                el[key] = rng.choice(BAD_VALUES)
        yield yaml.safe_dump(d)


@pytest.mark.parametrize("seed", range(4))
def test_mutated_netlists_raise_only_typed_one_line_errors(seed):
    for text in mutations(seed, 15):
        try:
            nl = rn.loads_netlist(text)
            rn.simulate(nl.network, 0.05)
        except rn.RegshockError as exc:
            assert "\n" not in str(exc) and str(exc)
