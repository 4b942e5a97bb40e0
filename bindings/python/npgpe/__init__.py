"""libnpgpe from Python: Newton policy gradients with parameter exploration.

A ctypes binding (no compilation step) of the C library libnpgpe.so.1:

    import numpy as np, npgpe

    def J(theta):                       # the host's own objective
        return -np.sum((theta - 1.0) ** 2)

    with npgpe.Optimizer(np.zeros(3), np.full(3, 0.5), batch_size=200) as opt:
        for _ in range(10):
            for _ in range(opt.batch_size):
                theta, sid = opt.ask()
                opt.tell(sid, J(theta))
            opt.step()
        print(opt.mean)                 # close to [1, 1, 1]

The library is found through $NPGPE_LIBRARY, else ctypes.util.find_library.
Errors raise NPGPEError subclasses (also ValueError, KeyError, ... as fits)
with the C library's message.
"""

from ._lib import (ABI_MAJOR, CorruptCheckpointError, InternalError, InvalidArgumentError,
                   NPGPEError, NumericError, OutOfMemoryError, StateError, Status,
                   UnknownIdError)
from .models import (LQR, Distance, FlightOutcome, Quadrotor, QuadrotorParameter,
                     QuadrotorReference)
from .optimizer import (Baseline, Estimator, Method, Optimizer, StepControl, StepFlags,
                        hessian_sample_bound, library_version, version_string)

__all__ = [
    'ABI_MAJOR', 'Baseline', 'CorruptCheckpointError', 'Distance', 'Estimator',
    'FlightOutcome', 'InternalError', 'InvalidArgumentError', 'LQR', 'Method', 'NPGPEError',
    'NumericError', 'Optimizer', 'OutOfMemoryError', 'Quadrotor', 'QuadrotorParameter',
    'QuadrotorReference',
    'StateError', 'Status', 'StepControl', 'StepFlags', 'UnknownIdError',
    'hessian_sample_bound', 'library_version', 'version_string',
]
