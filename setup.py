"""Packaging for VIMPPI: variational-integrator MPPI for the RealAIGym double pendulum."""

from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).parent
#: the manual's tools (mkdocs.yml, docs/): `mkdocs build --strict`, `mkdocs serve`
DOCS = ["mkdocs>=1.6", "mkdocs-material>=9.5", "mkdocstrings[python]>=0.26"]

setup(
    name="vimppi",
    version="0.1.0",
    description=(
        "Model Predictive Path Integral control with variational-integrator rollouts "
        "for the RealAIGym double pendulum (pendubot and acrobot), with a faithful "
        "evaluation harness, AR-EAPO warm start and a leaderboard."
    ),
    long_description=(HERE / "README.md").read_text(encoding="utf-8"),
    long_description_content_type="text/markdown",
    python_requires=">=3.10",
    # The repository's configs/ and scripts/ folders are shipped as the subpackages
    # vimppi_controller.configs (YAML package data, read through importlib.resources) and
    # vimppi_controller.cli (the console scripts' code): one copy of each, the same files in
    # a checkout and in a wheel.
    packages=[
        *find_packages(include=["vimppi_controller*", "ar_eapo_policy*"]),
        "vimppi_controller.cli",
        "vimppi_controller.configs",
    ],
    package_dir={"vimppi_controller.cli": "scripts", "vimppi_controller.configs": "configs"},
    package_data={
        "vimppi_controller.configs": ["*.yaml", "tune/*.yaml", "twin/*.yaml"],
        "ar_eapo_policy": ["models/*/*.zip", "models/*/*.pkl", "models/*/*.yaml"],
    },
    # `vimppi-X ARGS` is `python scripts/X.py ARGS` (the scripts' main(argv)).
    entry_points={
        "console_scripts": [
            "vimppi-simulate = vimppi_controller.cli.simulate:main",
            "vimppi-score = vimppi_controller.cli.score:main",
            "vimppi-leaderboard = vimppi_controller.cli.leaderboard:main",
            "vimppi-robustness = vimppi_controller.cli.robustness:main",
            "vimppi-performance = vimppi_controller.cli.performance:main",
            "vimppi-train-ar-eapo = vimppi_controller.cli.train_ar_eapo:main",
            "vimppi-benchmark-integrators = vimppi_controller.cli.benchmark_integrators:main",
            "vimppi-benchmark-harness = vimppi_controller.cli.benchmark_harness:main",
            "vimppi-benchmark-ar-eapo-policy = vimppi_controller.cli.benchmark_ar_eapo_policy:main",
            "vimppi-tune = vimppi_controller.cli.tune:main",
            "vimppi-recoveries = vimppi_controller.cli.recoveries:main",
        ],
        # what ar_eapo_policy adds to the core's registries, found by name
        # (vimppi_controller/plugins.py): the core imports nothing from it
        "vimppi.controllers": [
            "ar-eapo = ar_eapo_policy.controller:make_ar_eapo_controller",
            "ar-eapo-hardware = ar_eapo_policy.controller:make_ar_eapo_hardware_controller",
        ],
        "vimppi.warm_starts": ["ar_eapo = ar_eapo_policy.warm_start:AR_EAPO"],
        "vimppi.input_errors": ["policy_file = ar_eapo_policy.loader:PolicyFileError"],
    },
    install_requires=[
        "numpy>=1.24",
        "jax>=0.4.30",
        # JAX's dtypes: 0.7.0's extension takes 0.7-1.3 s to import here against 0.16 s for
        # 0.6.0, a second of every process's start-up (README, "VIMPPI controller")
        "ml_dtypes>=0.4,<0.7",
        "torch>=2.2",
        "stable-baselines3>=2.3",
        "gymnasium>=0.29",
        "pyyaml>=6.0",
        "scipy>=1.10",  # the LQR stabiliser's Riccati solver (JAX needs it too)
        "matplotlib>=3.7",
        "tqdm>=4.60",
    ],
    extras_require={
        # the tuner (scripts/tune.py): Optuna and its SQLite/SQLAlchemy storage
        "tune": ["optuna>=3.6"],
        # --executor ray: runs as Ray tasks on this machine or a cluster
        "cluster": ["ray>=2.9"],
        "docs": DOCS,
        # the tests exercise the tuner, Ray and the manual's build (about 20 s of extra
        # install from wheels); pytest-xdist spreads the suite over the cores
        # (pyproject.toml's addopts)
        "dev": [
            "pytest>=7.4",
            "pytest-xdist>=3.5",
            "ruff>=0.5",
            "optuna>=3.6",
            "ray>=2.9",
            *DOCS,
        ],
        "gpu": ["jax[cuda12]>=0.4.30"],
    },
    classifiers=[
        "Programming Language :: Python :: 3",
        "Topic :: Scientific/Engineering",
    ],
)
