"""`dcsim examples DIR`: copy the shipped models, cycles and data into DIR, to edit and run from there.

The copies keep the shipped layout (DIR/models, DIR/cycles, DIR/data), so the relative paths inside the models
(`../cycles/lift_7m.yaml`, `../data/pump_map_10cc.yaml`) point at the copies. Files already in DIR are kept
unless --force is given.
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path


def register(sub):
    e = sub.add_parser("examples", help="copy the shipped models, cycles and data into a folder, to edit and run",
                       description=__doc__.split("\n\n", 1)[1])
    e.add_argument("dir", help="target folder (created when missing)")
    e.add_argument("--force", action="store_true", help="overwrite files of the same name already in DIR")
    e.set_defaults(func=cmd_examples)


def copy_examples(target, force: bool = False) -> tuple[list[Path], list[Path]]:
    """Copy every shipped file into `target`; returns (copied, kept: existing files left as they were)."""
    from dcsim.foundations.resources import KINDS, shipped_root

    root, target = shipped_root(), Path(target)
    copied, kept = [], []
    for kind in KINDS:
        for source in sorted((root / kind).rglob("*")):
            if not source.is_file() or source.suffix not in (".yaml", ".csv"):
                continue
            dest = target / source.relative_to(root)
            if dest.exists() and not force:
                kept.append(dest)
                continue
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, dest)
            copied.append(dest)
    return copied, kept


def cmd_examples(args) -> int:
    target = Path(args.dir)
    if target.exists() and not target.is_dir():
        print(f"error: examples {args.dir}: exists and is not a folder", file=sys.stderr)
        return 2
    copied, kept = copy_examples(target, args.force)
    for kind in ("models", "cycles", "data"):
        n = sum(1 for p in copied if p.relative_to(target).parts[0] == kind)
        print(f"  {target / kind}/: {n} files")
    if kept:
        print(f"  kept {len(kept)} files already there (--force overwrites them), e.g. {kept[0]}")
    print(f"try: cd {target} && dcsim run models/test_rig_dc.yaml && dcsim compare models/excavator.yaml")
    return 0
