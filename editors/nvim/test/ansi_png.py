"""Draws a terminal capture with ANSI SGR colours (`tmux capture-pane -e -p`) into a PNG.

    python ansi_png.py PANE.ansi OUT.png

Handles what tmux emits: reset, bold, italic, underline, reverse, the 16 colours, the 256-colour
palette and 24-bit colours, for foreground and background. One character per cell, in DejaVu
Sans Mono. Needs Pillow.
"""

import re
import sys

from PIL import Image, ImageDraw, ImageFont

FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"
BOLD = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono-Bold.ttf"
SIZE = 16
PAD = 12
BASE16 = [
    (0x1d, 0x1f, 0x21), (0xcc, 0x66, 0x66), (0xb5, 0xbd, 0x68), (0xf0, 0xc6, 0x74),
    (0x81, 0xa2, 0xbe), (0xb2, 0x94, 0xbb), (0x8a, 0xbe, 0xb7), (0xc5, 0xc8, 0xc6),
    (0x66, 0x66, 0x66), (0xd5, 0x4e, 0x53), (0xb9, 0xca, 0x4a), (0xe7, 0xc5, 0x47),
    (0x7a, 0xa6, 0xda), (0xc3, 0x97, 0xd8), (0x70, 0xc0, 0xb1), (0xea, 0xea, 0xea),
]


def palette(n):
    """The xterm 256-colour palette."""
    if n < 16:
        return BASE16[n]
    if n < 232:
        n -= 16
        steps = [0, 95, 135, 175, 215, 255]
        return (steps[n // 36], steps[(n // 6) % 6], steps[n % 6])
    v = 8 + 10 * (n - 232)
    return (v, v, v)


DEFAULT_FG = palette(252)
DEFAULT_BG = palette(235)
SGR = re.compile(r"\x1b\[([0-9;:]*)m")


def cells(text):
    """Each line as a list of (char, fg, bg, bold, underline)."""
    fg, bg, bold, under, reverse = None, None, False, False, False
    lines = []
    for raw in text.rstrip("\n").split("\n"):
        row = []
        pos = 0
        for m in list(SGR.finditer(raw)) + [None]:
            end = m.start() if m else len(raw)
            for ch in raw[pos:end]:
                f, b = fg or DEFAULT_FG, bg or DEFAULT_BG
                if reverse:
                    f, b = b, f
                row.append((ch, f, b, bold, under))
            if not m:
                break
            pos = m.end()
            codes = [int(c) if c else 0 for c in re.split(r"[;:]", m.group(1))]
            i = 0
            while i < len(codes):
                c = codes[i]
                if c == 0:
                    fg, bg, bold, under, reverse = None, None, False, False, False
                elif c == 1:
                    bold = True
                elif c == 22:
                    bold = False
                elif c == 4:
                    under = True
                elif c == 24:
                    under = False
                elif c == 7:
                    reverse = True
                elif c == 27:
                    reverse = False
                elif 30 <= c <= 37:
                    fg = palette(c - 30)
                elif 90 <= c <= 97:
                    fg = palette(c - 90 + 8)
                elif 40 <= c <= 47:
                    bg = palette(c - 40)
                elif 100 <= c <= 107:
                    bg = palette(c - 100 + 8)
                elif c == 39:
                    fg = None
                elif c == 49:
                    bg = None
                elif c in (38, 48) and i + 1 < len(codes):
                    if codes[i + 1] == 5 and i + 2 < len(codes):
                        colour = palette(codes[i + 2])
                        i += 2
                    elif codes[i + 1] == 2 and i + 4 < len(codes):
                        colour = tuple(codes[i + 2 : i + 5])
                        i += 4
                    else:
                        colour = None
                    if c == 38:
                        fg = colour
                    else:
                        bg = colour
                i += 1
        lines.append(row)
    return lines


def main(src, dst):
    with open(src, encoding="utf-8", errors="replace") as f:
        lines = cells(f.read())
    font = ImageFont.truetype(FONT, SIZE)
    bold = ImageFont.truetype(BOLD, SIZE)
    cw = round(font.getlength("M"))
    ch = round(SIZE * 1.3)
    cols = max(len(r) for r in lines)
    img = Image.new("RGB", (2 * PAD + cols * cw, 2 * PAD + len(lines) * ch), DEFAULT_BG)
    draw = ImageDraw.Draw(img)
    for y, row in enumerate(lines):
        for x, (c, fg, bg, b, u) in enumerate(row):
            x0, y0 = PAD + x * cw, PAD + y * ch
            draw.rectangle([x0, y0, x0 + cw - 1, y0 + ch - 1], fill=bg)
            if c in "─│╭╮╰╯":
                # Box drawing by lines, so borders join across cells.
                mx, my = x0 + cw // 2, y0 + ch // 2
                right, left = x0 + cw, x0
                if c == "─":
                    draw.line([left, my, right, my], fill=fg)
                elif c == "│":
                    draw.line([mx, y0, mx, y0 + ch], fill=fg)
                elif c == "╭":
                    draw.line([mx, my, right, my], fill=fg)
                    draw.line([mx, my, mx, y0 + ch], fill=fg)
                elif c == "╮":
                    draw.line([left, my, mx, my], fill=fg)
                    draw.line([mx, my, mx, y0 + ch], fill=fg)
                elif c == "╰":
                    draw.line([mx, y0, mx, my], fill=fg)
                    draw.line([mx, my, right, my], fill=fg)
                else:
                    draw.line([mx, y0, mx, my], fill=fg)
                    draw.line([left, my, mx, my], fill=fg)
                continue
            if c != " ":
                draw.text((x0, y0 + 2), c, font=bold if b else font, fill=fg)
            if u:
                draw.line([x0, y0 + ch - 3, x0 + cw - 1, y0 + ch - 3], fill=fg)
    img.save(dst)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
