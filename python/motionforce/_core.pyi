from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

def simulate(config_json: str) -> dict[str, npt.NDArray[np.float64]]: ...
def validate(config_json: str) -> None: ...
