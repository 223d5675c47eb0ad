"""Shared command-line handling of the example scripts (each writes one PNG)."""

import argparse
from pathlib import Path


def output_path(description: str, default_name: str, argv=None) -> Path:
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("-o", "--output", default=str(Path("out") / default_name), help=f"PNG to write (default out/{default_name})")
    return Path(ap.parse_args(argv).output)
