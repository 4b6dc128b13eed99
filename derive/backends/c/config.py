"""The C backend: C99 with no allocation and only <math.h>; a header and a source per robot.
Its names fold case (the parameter macros are upper case); `inverse_dynamics` also gets a float
variant."""
from derive import naming
from derive.backends.base import Backend
from derive.backends.c.model import c_model

C = Backend("C", naming.C_RESERVED, folds_case=True, model=c_model, context=(("single", ("inverse_dynamics",)),),
            outputs=(("c/robot.h.j2", "c/{robot}.h"), ("c/robot.c.j2", "c/{robot}.c")))
