"""libnpgpe from Python: Newton policy gradients with parameter exploration.

A ctypes binding (no compilation step) of the C library libnpgpe.so.1:

    import numpy as np, npgpe

    def J(theta):                       # the host's own objective
        return -np.sum((theta - 1.0) ** 2)

    with npgpe.Optimizer(np.zeros(3), np.full(3, 0.5), batch_size=200) as opt:
        opt.optimize(J, iterations=10)  # maximizes J; minimize=True for a cost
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
from .optimizer import (Baseline, Estimator, Method, Option, Optimizer, Safeguard, StepControl,
                        StepFlags, StopReason, hessian_sample_bound, library_version,
                        option_info, version_string)

__all__ = [
    'ABI_MAJOR', 'Baseline', 'CorruptCheckpointError', 'Distance', 'Estimator',
    'FlightOutcome', 'InternalError', 'InvalidArgumentError', 'LQR', 'Method', 'NPGPEError',
    'NumericError', 'Option', 'Optimizer', 'OutOfMemoryError', 'Quadrotor', 'QuadrotorParameter',
    'QuadrotorReference', 'Safeguard',
    'StateError', 'Status', 'StepControl', 'StepFlags', 'StopReason', 'UnknownIdError',
    'hessian_sample_bound', 'library_version', 'option_info', 'version_string',
]
