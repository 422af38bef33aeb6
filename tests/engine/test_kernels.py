"""The compiled kernel really uses the vector width it asks for."""

import pytest
from railslosh.engine import backend

pytestmark = pytest.mark.skipif(not backend.numba_available(), reason="numba not installed")


@pytest.mark.slow  # compiles uncached copies of the kernels
def test_kernel_uses_512_bit_vectors_where_the_cpu_has_them():
    from railslosh.engine import simd

    width = simd.vector_width()
    if simd.cpu_has_avx512():
        assert width == 512, "the prefer-vector-width=512 request did not reach LLVM"
    else:
        assert width in (128, 256)
