"""The schema module's readers of JSON values, shared by every file format."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cmaplan.schema import numeric_array


def fail(message: str) -> ValueError:
    return ValueError(f"file.json: {message}")


@pytest.mark.parametrize(
    ("value", "shape", "message"),
    [
        (["1", "2"], (None,), "key 'k': expected numbers, found strings"),
        ([True, False], (None,), "key 'k': expected numbers, found booleans"),
        ([1.0, None], (None,), "key 'k': expected numbers, found nulls, objects or mixed values"),
        ([[1.0, 2.0], [3.0]], (None, 2), "key 'k': expected numbers in rows of equal length, found rows of"),
        ([[1.0, 2.0, 3.0]], (None, 2), r"key 'k': expected an array of shape n x 2, found shape \(1, 3\)"),
        ([1.0, 2.0], (3,), r"key 'k': expected an array of shape 3, found shape \(2,\)"),
        ([1.0, math.nan], (None,), "key 'k': expected finite numbers, found NaN or infinity"),
        ([1.0, math.inf], (None,), "key 'k': expected finite numbers, found NaN or infinity"),
        (5.0, (None,), r"key 'k': expected an array of shape n, found shape \(\)"),
        ([], (None, 3), r"key 'k': expected an array of shape n x 3, found shape \(0,\)"),
    ],
)
def test_numeric_arrays_name_what_was_expected_and_found(value, shape, message):
    with pytest.raises(ValueError, match=f"^file.json: {message}"):
        numeric_array(value, "k", fail, shape)


def test_numeric_arrays_read_numbers_and_empty_lists_where_allowed():
    array = numeric_array([[1, 2.5], [3, 4]], "k", fail, (None, 2))
    assert array.dtype == float and array.tolist() == [[1.0, 2.5], [3.0, 4.0]]
    assert numeric_array([], "k", fail, (4, None, 3), empty_ok=True).shape == (4, 0, 3)
    np.testing.assert_array_equal(numeric_array([7], "k", fail, (1,)), [7.0])
