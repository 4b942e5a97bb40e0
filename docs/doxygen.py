#!/usr/bin/env python3
"""Runs Doxygen on the Doxyfile, then shapes the man pages it wrote in
OUTDIR/man3: npgpe(3) and npgpe_models(3) become the pages of the two headers
(npgpe.h(3), npgpe_models.h(3)) instead of the opaque struct's page, and the
page of the include directory (named after its absolute path) is dropped.

  doxygen.py DOXYGEN DOXYFILE OUTDIR
"""
import glob
import os
import subprocess
import sys

doxygen, doxyfile, outdir = sys.argv[1:4]
subprocess.run([doxygen, doxyfile], check=True)
man3 = os.path.join(outdir, 'man3')
for page in glob.glob(os.path.join(man3, '_*.3')):
    os.remove(page)
for name in ('npgpe', 'npgpe_models'):
    with open(os.path.join(man3, name + '.3'), 'w') as f:
        f.write('.so man3/%s.h.3\n' % name)
