"""The baselines' names and defaults, as plain values: this module imports nothing, so the CLI's parser reads them
without torch."""

#: The edit methods compared (paper Sec. 4.6, Table 4): GENIE, boundary sensitivity and gradient descent.
EDIT_METHODS = ("genie", "bs-last", "gd-sdf-last", "gd-sdf-last-cached", "gd-bs-last", "gd-bs-all")
#: The paper's number of Adam steps for every gradient baseline.
DEFAULT_STEPS = 400
