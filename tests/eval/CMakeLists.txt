# Tests for eval/ (srq_test / srq_benchmark targets).
