srq_test(srq_risk_geometry_tests
  SOURCES polyline_test.cpp route_test.cpp
  DEPS srq_risk
  LABELS risk)
