"""The demo's defaults, as plain values: this module imports nothing, so the CLI's parser reads them without torch."""

#: Grid nodes per axis of the demo's meshes.
DEMO_RESOLUTION = 192
