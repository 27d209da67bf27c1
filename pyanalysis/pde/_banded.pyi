# The compiled module of _banded.c; pyanalysis.pde.banded is its interface
import numpy as np
from numpy.typing import NDArray

def factorise(ab: NDArray[np.float64], kl: int, ku: int, pivots: NDArray[np.intc], /) -> int: ...
def solve(lu: NDArray[np.float64], kl: int, ku: int, pivots: NDArray[np.intc],
          b: NDArray[np.float64], /) -> None: ...
