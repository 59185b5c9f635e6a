#!/usr/bin/env python3
"""Turns a TORCS segment table (name type lg|arc radius endradius grade%) into a griplimit track
file's [[segment]] list. Usage: torcs_table_to_toml.py TABLE > segments.toml
The header of the track file (width, surfaces, ...) is written by hand; see tracks/brondehach.toml."""
import sys

BUMPY = set()  # filled by --bumpy FIRST:LAST
args = sys.argv[1:]
bumpy_range = None
if args and args[0] == "--bumpy":
    bumpy_range = args[1].split(":")
    args = args[2:]
rows = [l.split() for l in open(args[0]) if l.strip() and not l.startswith("#")]
inside = False
for r in rows:
    name, kind, lg, r0, r1, grade = r[:6]
    if bumpy_range and name == bumpy_range[0]:
        inside = True
    print("[[segment]]")
    print(f'name = "{name}"')
    if kind == "str":
        print('type = "straight"')
        print(f"length_m = {float(lg)}")
    else:
        print(f'type = "{"left" if kind == "lft" else "right"}"')
        print(f"arc_deg = {float(lg)}")
        print(f"radius_start_m = {float(r0)}")
        if r1 != r0:
            print(f"radius_end_m = {float(r1)}")
    print(f"grade_pct = {float(grade)}")
    if inside:
        print("bumps = { rms_height_m = 0.008, wavelength_m = 9.0 }")
    if bumpy_range and name == bumpy_range[1]:
        inside = False
    print()
