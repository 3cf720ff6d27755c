# Tests for mapping/ (srq_test / srq_benchmark targets).
