# srq_mapping: see ../shared/DESIGN.md (layout). Targets are added by the issue that builds this module.
