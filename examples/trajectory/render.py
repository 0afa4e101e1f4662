#!/usr/bin/env python3
"""Draws the last frames of an extended XYZ trajectory of `granhydro simulate --trajectory` as
an SVG strip: each frame a side view (x horizontal, z up, in grain diameters d) of the grains as
discs of radius 1/2, shaded by speed, with the floor at its height and the tube's walls. The
standard library only.

    python3 examples/trajectory/render.py TRAJ.xyz OUT.svg [--last K]
"""

import sys


def frames(path):
    """The frames of an extended XYZ file: (keys of the comment line, rows of floats)."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        n = int(lines[i])
        keys = {}
        rest = lines[i + 1].strip()
        while rest:
            key, after = rest.split("=", 1)
            if after.startswith('"'):
                value, rest = after[1:].split('"', 1)
            else:
                value, _, rest = after.partition(" ")
            keys[key.strip()] = value
            rest = rest.strip()
        rows = [[float(x) for x in line.split()[1:]] for line in lines[i + 2:i + 2 + n]]
        yield keys, rows
        i += n + 2


def shade(speed, top):
    """Blue (slow) to orange (fast)."""
    u = min(speed / top, 1.0)
    slow, fast = (40, 90, 160), (230, 120, 30)
    r, g, b = (round(s + u * (f - s)) for s, f in zip(slow, fast))
    return f"#{r:02x}{g:02x}{b:02x}"


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    last = int(argv[argv.index("--last") + 1]) if "--last" in argv else 5
    shown = list(frames(argv[1]))[-last:]
    scale, z_low, z_top = 22.0, -1.5, 16.0
    diameter = float(shown[0][0].get("tube_diameter", "6"))
    half = 0.5 * diameter
    width_d, gap = diameter, 1.2
    panel = width_d * scale
    margin, head = 30.0, 58.0
    width = 2 * margin + last * panel + (last - 1) * gap * scale
    height = head + (z_top - z_low) * scale + 46.0
    speeds = [sum(v * v for v in r[3:6]) ** 0.5 for _, rows in shown for r in rows]
    top = max(speeds) if speeds else 1.0
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.2f} {height:.2f}" font-family="sans-serif">',
        f'<rect width="{width:.2f}" height="{height:.2f}" fill="white"/>',
        f'<text x="{width / 2:.2f}" y="24" font-size="17" text-anchor="middle" fill="#222">'
        "N60 Γ15: the simulated bed through one cycle of the floor (side view)</text>",
        f'<text x="{width / 2:.2f}" y="44" font-size="13" text-anchor="middle" fill="#444">'
        f"grains shaded by speed, blue 0 to orange {top:.1f} (g d)^1/2; floor in grey</text>",
    ]
    base = head + z_top * scale  # where z = 0 is drawn
    bottom = base - z_low * scale
    for k, (keys, rows) in enumerate(shown):
        x0 = margin + k * (panel + gap * scale)
        floor = float(keys.get("floor_height", "0"))
        out.append(f'<rect x="{x0:.2f}" y="{head:.2f}" width="{panel:.2f}" '
                   f'height="{bottom - head:.2f}" fill="#f6f6f6" stroke="#888"/>')
        fy = base - floor * scale
        out.append(f'<rect x="{x0:.2f}" y="{fy:.2f}" width="{panel:.2f}" '
                   f'height="{max(bottom - fy, 0):.2f}" fill="#999"/>')
        for r in sorted(rows, key=lambda r: r[1]):  # far grains first
            cx = x0 + (r[0] + half) * scale
            cy = base - r[2] * scale
            if cy < head:
                continue
            speed = sum(v * v for v in r[3:6]) ** 0.5
            out.append(f'<circle cx="{cx:.2f}" cy="{cy:.2f}" r="{0.5 * scale:.2f}" '
                       f'fill="{shade(speed, top)}" stroke="#222" stroke-width="0.6"/>')
        t_ms = 1e3 * float(keys["Time"])
        out.append(f'<text x="{x0 + panel / 2:.2f}" y="{bottom + 24:.2f}" font-size="13" '
                   f'text-anchor="middle" fill="#222">t = {t_ms:.0f} ms</text>')
    out.append("</svg>")
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main(sys.argv)
