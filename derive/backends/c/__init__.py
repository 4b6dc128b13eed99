"""The C backend: C99 with no allocation and only <math.h>; a header and a source per robot.
Its names fold case (the parameter macros are upper case); `inverse_dynamics` also gets a float
variant."""
