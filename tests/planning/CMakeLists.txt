# Tests for planning/ (srq_test / srq_benchmark targets).
