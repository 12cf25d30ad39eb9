"""Tuning controller configs with Optuna (``scripts/tune.py``).

* ``space``: YAML search spaces over the dotted config keys of ``--set``;
* ``objectives``: a configuration's score on a seed through the leaderboards' run stores;
* ``study``: the Optuna study (storage, pruning, progress), held-out re-scoring, report.

Optuna is the optional extra ``tune`` (``pip install -e ".[tune]"``); nothing here
imports it at import time.
"""
