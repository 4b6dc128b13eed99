"""The Python backend: one numpy module per robot, batched over leading axes."""
from derive import naming
from derive.backends.base import Backend
from derive.backends.python.model import python_model

PYTHON = Backend("Python", naming.PYTHON_RESERVED, folds_case=False, model=python_model,
                 outputs=(("python/robot.py.j2", "python/{robot}.py"),))
