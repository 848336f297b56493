"""Blender snippet of tests/authoring/test_scripting.py (INSTALLED_PRELUDE)."""

import hashlib
import importlib
import sys
import time
from typing import TYPE_CHECKING

import addon_utils
import numpy as np

if TYPE_CHECKING:
    from ..child import bpy, emit


def _raise(exc):
    raise exc


PKG = "bl_ext.user_default.tam_hatching"
addon_utils.enable(PKG, default_set=True, handle_error=_raise)
gpen = importlib.import_module(PKG + ".authoring.canvas")
tam_assets = importlib.import_module(PKG + ".assets.datablocks")
bake = importlib.import_module(PKG + ".core.bake")
jobs = importlib.import_module(PKG + ".jobs")
