"""motionforce: robust and adaptive robust motion/force control of holonomic and
nonholonomic mechanical systems.

>>> import motionforce as mf
>>> cfg = mf.scenario("paper-holonomic").replace(duration=1.0)
>>> result = mf.simulate(cfg)
>>> result.q.shape[1], float(result.t[-1])
(2, 1.0)
"""

from . import _core
from .batch import simulate, simulate_many
from .compare import CompareResult, compare
from .config import (
    CartOnRail,
    Config,
    Controller,
    ControllerModel,
    Disturbance,
    KnifeEdge,
    NLinkArm,
    PlantConfig,
    PythonPlant,
    Reference,
    RollingDisk,
    Schedule,
    Trolley,
    TwoLinkCircle,
    UrdfRobot,
)
from .errors import (
    AllocationError,
    ConfigError,
    ConstraintDriftError,
    ConstraintDriftWarning,
    DivergenceError,
    FileError,
    InputError,
    JointLimitWarning,
    MissingDependencyError,
    MotionForceError,
    MotionForceWarning,
    NotRecordedError,
    SingularMatrixError,
    StiffnessWarning,
    UrdfWarning,
)
from .kinematics import JointLimit, RigidBodyModel
from .property2 import BoundsEstimate, bounds
from .result import Result
from .scenarios import scenario, scenarios
from .stepping import Simulator, StandaloneController
from .study import Study, StudyResult, study

__version__ = _core.__version__

__all__ = [
    "AllocationError",
    "BoundsEstimate",
    "CartOnRail",
    "CompareResult",
    "Config",
    "ConfigError",
    "ConstraintDriftError",
    "ConstraintDriftWarning",
    "Controller",
    "ControllerModel",
    "Disturbance",
    "DivergenceError",
    "FileError",
    "InputError",
    "JointLimit",
    "JointLimitWarning",
    "KnifeEdge",
    "MissingDependencyError",
    "MotionForceError",
    "MotionForceWarning",
    "NLinkArm",
    "NotRecordedError",
    "PlantConfig",
    "PythonPlant",
    "Reference",
    "Result",
    "RigidBodyModel",
    "RollingDisk",
    "Schedule",
    "SingularMatrixError",
    "Simulator",
    "StandaloneController",
    "StiffnessWarning",
    "Study",
    "StudyResult",
    "Trolley",
    "TwoLinkCircle",
    "UrdfRobot",
    "UrdfWarning",
    "bounds",
    "compare",
    "scenario",
    "scenarios",
    "simulate",
    "simulate_many",
    "study",
]
