# Tests for dds/ (srq_test / srq_benchmark targets).
