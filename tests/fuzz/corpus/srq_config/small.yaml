risk:
  srq:
    horizon_s: 4.0
planning: {}
mapping: {}
