"""common.arrays: distinct rows by their bytes, text columns from codes."""

import numpy as np
import pytest

from guided_exploration.common.arrays import distinct_rows, text_column


def test_distinct_rows_by_their_bytes():
    a = np.array([[1.0, 2.0], [1.0, 2.0], [0.0, 1.0], [-0.0, 1.0], [1.0, 2.0]])
    b = np.array([3, 3, 3, 3, 4], dtype=np.int8)
    first, inverse = distinct_rows(a, b)
    np.testing.assert_array_equal(first, [0, 2, 3, 4])  # -0.0 is not 0.0 here; b splits the last
    np.testing.assert_array_equal(inverse, [0, 0, 1, 2, 3])
    for x in (a, b):
        np.testing.assert_array_equal(x[first][inverse], x)
    empty = distinct_rows(np.zeros((0, 3)), np.zeros(0))
    assert [len(x) for x in empty] == [0, 0]
    with pytest.raises(ValueError, match="differ in length"):
        distinct_rows(a, b[:3])


def test_text_column_is_the_texts_at_the_codes():
    column = text_column(["a", "bc"], np.array([1, 0, 1]))
    assert column.tolist() == ["bc", "a", "bc"]
    assert column.dtype == "str"
