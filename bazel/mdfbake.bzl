"""Bazel rules for mdfbake: one hermetic `mdfbake bake` per scene, its outputs declared.

mdfbake_program names the program and the module it loads at run time (mdfbake-oiio.so,
from beside the program; the shaders are compiled in). mdfbake_material bakes one scene
into bazel-bin/<package>/<name>/, declaring every file of `outs`: the names that
`mdfbake bake --hermetic --list-outputs --json SCENE` gives, which `mdfbake emit bazel
SCENES...` writes into a BUILD file (a generator: the list is made before the build, by
the program, and checked in beside the scenes). No external repository is needed.
"""

MdfbakeInfo = provider(
    doc = "The mdfbake program and what it loads at run time.",
    fields = {
        "program": "File: the mdfbake executable",
        "module": "File: mdfbake-oiio.so, in the program's directory",
    },
)

def _mdfbake_program_impl(ctx):
    program = ctx.file.program
    module = ctx.file.module
    if module.dirname != program.dirname or module.basename != "mdfbake-oiio.so":
        fail("module: mdfbake loads mdfbake-oiio.so from its own directory, %s, not %s" %
             (program.dirname, module.path))
    return [
        DefaultInfo(files = depset([program, module])),
        MdfbakeInfo(program = program, module = module),
    ]

mdfbake_program = rule(
    implementation = _mdfbake_program_impl,
    doc = "The mdfbake program (an installed or built one) with its image module beside it.",
    attrs = {
        "program": attr.label(allow_single_file = True, mandatory = True),
        "module": attr.label(allow_single_file = [".so"], mandatory = True),
    },
)

def _mdfbake_material_impl(ctx):
    tool = ctx.attr.program[MdfbakeInfo]
    if "manifest.json" not in ctx.attr.outs:
        fail("outs: every bake writes manifest.json: list it (mdfbake emit bazel does)")
    outs = []
    manifest = None
    for name in ctx.attr.outs:
        if name.startswith("/") or name.startswith("../") or "/../" in name:
            fail("outs: %s leaves the output directory" % name)
        f = ctx.actions.declare_file(ctx.attr.name + "/" + name)
        outs.append(f)
        if name == "manifest.json":
            manifest = f
    args = ctx.actions.args()
    args.add("bake")
    args.add_all(["--hermetic", "--quiet", "--allow-outside"])
    args.add("--out-dir", manifest.dirname)
    args.add_all(ctx.attr.flags)
    args.add("--")
    args.add(ctx.file.scene)
    ctx.actions.run(
        executable = tool.program,
        arguments = [args],
        inputs = depset([ctx.file.scene, tool.module] + ctx.files.data),
        outputs = outs,
        mnemonic = "MdfbakeBake",
        progress_message = "Baking %s" % ctx.file.scene.short_path,
    )
    return [DefaultInfo(files = depset(outs))]

mdfbake_material = rule(
    implementation = _mdfbake_material_impl,
    doc = "Bakes one scene (mdfbake bake --hermetic) into bazel-bin/<package>/<name>/.",
    attrs = {
        "scene": attr.label(allow_single_file = [".toml"], mandatory = True),
        "data": attr.label_list(
            allow_files = True,
            doc = "The files the scene reads (mdfbake bake --list-inputs, less the scene).",
        ),
        "outs": attr.string_list(
            mandatory = True,
            doc = "Every file the bake writes, relative to its output directory " +
                  "(mdfbake bake --hermetic --list-outputs --json: each output's name).",
        ),
        "flags": attr.string_list(
            doc = "More flags of mdfbake bake: --threads=N, --max-image-pixels=N, ...",
        ),
        "program": attr.label(
            default = Label("//tools:mdfbake"),
            providers = [MdfbakeInfo],
            cfg = "exec",
        ),
    },
)
