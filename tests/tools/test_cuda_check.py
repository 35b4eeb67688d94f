"""tools/cuda_check.py on a machine without CUDA says so."""
import pytest
import torch
from conftest import run_python


@pytest.mark.skipif(torch.cuda.is_available(), reason='checks the no-CUDA message')
def test_cuda_check_without_cuda_says_so():
    out = run_python(['tools/cuda_check.py'], timeout=120, check=False)
    assert out.returncode != 0
    assert 'no CUDA device here' in out.stderr and '--device cpu' in out.stderr
