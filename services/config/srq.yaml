# srq default configuration. Every key: # [unit] meaning (default, source).
# Unknown keys are an error at start-up. Sections mirror the Options structs of each module.

mapping:

risk:

planning:
