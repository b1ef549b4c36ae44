"""Shared by the tests of interface keys added after checkpoints existed: the physics hash of
a resolved config as an earlier version, which had no such key, wrote it."""
from __future__ import annotations

import copy

from psph.run import physics_hash


def hash_without(cfg: dict, key: str) -> str:
    """physics_hash of cfg with interface.<key> removed (a checkpoint of an earlier version)."""
    c = copy.deepcopy(cfg)
    del c["interface"][key]
    return physics_hash(c)
