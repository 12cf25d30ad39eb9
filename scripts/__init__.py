"""The command-line scripts (``python scripts/<name>.py``).

``setup.py`` ships this folder as the package ``vimppi_controller.cli``, so an
installed ``vimppi-<name>`` command runs the same ``main(argv)`` as the script.
"""
