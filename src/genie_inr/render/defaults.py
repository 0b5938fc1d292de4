"""Picture sizes a render accepts, as plain values: this module imports nothing, so the CLI's parser reads them
without numpy, VTK or matplotlib."""

#: Panel sides accepted, and the largest picture side: beyond it VTK aborts the process instead of raising.
MIN_PANEL_SIZE, MAX_PANEL_SIZE = 16, 4096
MAX_PICTURE_SIDE = 16384
