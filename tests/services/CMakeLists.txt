# Tests for services/ (srq_test / srq_benchmark targets).
