#!/usr/bin/env python3
"""The settings stated in the docs' paper tables are the programs' defaults:

  check_settings.py DOC.md table1=PROGRAM figure2=PROGRAM table2=PROGRAM

Each program's --help lists its settings ("--quick   20 runs, ..."). Every
table of DOC.md whose heading names a program's table and a setting
("#### Table I — ... (quick setting)") must state, in the caption under it,
the runs per cell, iterations, iteration cap and flights per step that
--help gives for that setting. Exit 1 naming each difference.
"""

import re
import subprocess
import sys

TABLES = {'Table I': 'table1', 'Figure 2': 'figure2', 'Table II': 'table2'}

# What --help says, per setting: "--quick   20 runs, N in {...}, cap 1000".
HELP = {
    'runs': r'(\d+) runs',
    'iterations': r'(\d+) iterations',
    'cap': r'cap (\d+)',
    'flights': r'(\d+) flights',
}
# How the captions say it.
CAPTION = {
    'runs': [r'over (\d+) runs per cell', r'out of (\d+) per cell'],
    'iterations': [r'within (\d+) iterations', r'last of (\d+) iterations'],
    'cap': [r'Cap (\d+) iterations'],
    'flights': [r'(\d+) flights per step'],
}


def settings_from_help(program):
    text = subprocess.run([program, '--help'], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True).stdout
    out = {}
    for m in re.finditer(r'(?m)^\s*--(quick|medium|full)\s{2,}(.*)$', text):
        values = {}
        for key, pattern in HELP.items():
            v = re.search(pattern, m.group(2))
            if v:
                values[key] = int(v.group(1))
        # The generic flag list repeats --quick etc. without numbers.
        out.setdefault(m.group(1), {}).update(values)
    return out


def tables_in_doc(text):
    """(table name, setting, caption text) for each table heading."""
    heads = list(re.finditer(r'(?m)^#+ (Table II|Table I|Figure 2)\b.*\((quick|medium|full) setting\)\s*$', text))
    for i, h in enumerate(heads):
        end = heads[i + 1].start() if i + 1 < len(heads) else len(text)
        body = text[h.end():end]
        nxt = re.search(r'(?m)^#', body)
        yield h.group(1), h.group(2), body[:nxt.start()] if nxt else body


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    doc = argv[0]
    programs = dict(a.split('=', 1) for a in argv[1:])
    defaults = {name: settings_from_help(path) for name, path in programs.items()}
    text = open(doc).read()
    bad = checked = 0
    for table, setting, caption in tables_in_doc(text):
        program = TABLES[table]
        if program not in defaults:
            continue
        want = defaults[program].get(setting)
        if not want:
            print('%s: npgpe-%s --help lists no --%s setting' % (doc, program, setting))
            bad += 1
            continue
        for key, value in want.items():
            said = [int(m.group(1)) for p in CAPTION[key] for m in re.finditer(p, caption)]
            checked += 1
            if not said:
                print('%s: %s (%s setting) does not state its %s (npgpe-%s: %d)'
                      % (doc, table, setting, key, program, value))
                bad += 1
            elif any(v != value for v in said):
                print('%s: %s (%s setting) says %s %s; npgpe-%s --%s runs %d'
                      % (doc, table, setting, key, said, program, setting, value))
                bad += 1
            else:
                print('%s (%s setting): %s %d, as npgpe-%s' % (table, setting, key, value, program))
    if checked == 0:
        print('%s: no table with a known setting found' % doc)
        return 1
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
