"""A user's Python script against an installed libnpgpe (install_test.py):
the installed package, on PYTHONPATH = npgpe.pc's pythondir and with no
NPGPE_LIBRARY or LD_LIBRARY_PATH, loads the installed library and runs Newton
PGPE (mirrored pairs, 1000 per estimate) on J(theta) = -1/2 |theta - t|^2;
exits 0 when the mean lands on t.

  consumer.py EXPECTED_LIBDIR
"""
import os
import sys

import numpy as np

import npgpe
from npgpe import _lib

libdir = os.path.realpath(sys.argv[1])
loaded = os.path.realpath(os.path.dirname(_lib.lib().path))
print('npgpe %s from %s, library %s loaded from %s'
      % (npgpe.version_string(), os.path.dirname(npgpe.__file__), _lib.lib().path, loaded))
if loaded != libdir:
    sys.exit('the package loaded %s, not the library installed in %s' % (_lib.lib().path, libdir))

t = np.array([1.0, -2.0, 0.5])
with npgpe.Optimizer(np.zeros(3), np.full(3, 0.5), batch_size=2000,
                     method=npgpe.Method.NEWTON, seed=1, antithetic=True) as opt:
    for _ in range(6):
        for _ in range(opt.batch_size):
            theta, sid = opt.ask()
            opt.tell(sid, -0.5 * float(np.sum((theta - t) ** 2)))
        opt.step()
    mu = np.array(opt.mean)
print('mu =', mu, 'optimum', t)
sys.exit(0 if np.max(np.abs(mu - t)) < 0.05 else 2)
