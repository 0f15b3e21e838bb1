"""The text of the ``posekit demo`` sections: arrays printed the same way in every section."""

from typing import Any

import numpy as np


def arr(a: Any, digits: int = 6) -> str:
    """``a`` as one comma-separated line (or block) with ``digits`` decimals, tiny values as 0."""
    return np.array2string(np.asarray(a), precision=digits, suppress_small=True, separator=", ")
