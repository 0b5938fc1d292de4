"""The subcommands: each one's name, the module that parses and runs it, and its line in ``genie-inr --help``.

:func:`genie_inr.cli.main.build_parser` reads this table before it imports any command module, so that a
command's parse (its ``--help``, its argument errors) imports that command's module alone, and
``genie-inr --help`` lists every command while importing none.
"""

#: name: (module, one-line help), in the order ``genie-inr --help`` lists them.
COMMANDS = {
    "fit": ("genie_inr.cli.fit_command", "fit a neural SDF to a shape"),
    "mesh": ("genie_inr.cli.mesh_command", "extract a mesh from a model"),
    "metrics": ("genie_inr.cli.metrics_command", "Chamfer/Hausdorff distance between two meshes"),
    "render": ("genie_inr.cli.render_command", "render meshes to a PNG"),
    "modes": ("genie_inr.cli.modes_command", "Gram eigenmodes of a model"),
    "edit": ("genie_inr.cli.edit_command", "one-shot closed-form edit of a head"),
    "space": ("genie_inr.cli.space_command", "design space of a head: its top-k Gram modes in SDF units"),
    "explore": (
        "genie_inr.cli.explore_command",
        "random shapes of a design space, a validity table and per-mode sensitivities",
    ),
    "import": ("genie_inr.cli.import_command", "import an authors' GENIE model"),
    "lift": (
        "genie_inr.cli.lift_command",
        "lift a model's last layer onto a partition of unity (local, span-rich edits)",
    ),
    "deform": ("genie_inr.cli.deform_command", "deform a mesh with a brush into a sequence of meshes"),
    "study": ("genie_inr.cli.study_command", "run one of the paper's studies"),
    "demo": ("genie_inr.cli.demo_command", "mesh, measure and render the bundled bunny model"),
    "view": ("genie_inr.cli.view_command", "edit a model interactively in the browser"),
}

#: The one-line help of each command, as its module's parser gives it.
COMMAND_HELP = {name: summary for name, (_, summary) in COMMANDS.items()}
