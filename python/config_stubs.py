"""Writes the module's type stubs: the hand-written ndtslam.pyi, then the configuration classes
as the built module defines them (they come from the library's key table, so are not typed in).

usage: config_stubs.py MODULE_DIR STUBS_IN STUBS_OUT"""
import dataclasses
import os
import sys


def class_stub(cls):
    lines = [f"class {cls.__name__}:"]
    lines.append('    """' + cls.__doc__.replace("\n", "\n    ") + '"""')
    for f in dataclasses.fields(cls):
        kind = f.type.__name__ if dataclasses.is_dataclass(f.type) else {list: "List[float]"}.get(f.type, f.type.__name__)
        lines.append(f"    {f.name}: {kind}")
    lines.append("    def __init__(self, " + ", ".join(f"{f.name}: {'List[float]' if f.type is list else f.type.__name__} = ..."
                                               for f in dataclasses.fields(cls)) + ") -> None: ...")
    lines.append("    def to_dict(self) -> Dict[str, Any]: ...")
    lines.append("    @classmethod")
    lines.append(f"    def from_dict(cls, d: Dict[str, Any], mode: Optional[str] = None) -> \"{cls.__name__}\": ...")
    if cls.__name__ == "Config":
        lines.append("    @classmethod")
        lines.append("    def preset(cls, mode: str) -> \"Config\": ...")
    return "\n".join(lines) + "\n"


def main(module_dir, stubs_in, stubs_out):
    sys.path.insert(0, module_dir)
    import ndtslam
    classes = [v for v in vars(ndtslam).values() if isinstance(v, type) and dataclasses.is_dataclass(v)]
    text = open(stubs_in).read() + "\n# The configuration classes (config.py), one per section of run --config.\n"
    text += "\n".join(class_stub(c) for c in classes)
    tmp = stubs_out + ".tmp"
    with open(tmp, "w") as out:
        out.write(text)
    os.replace(tmp, stubs_out)


if __name__ == "__main__":
    main(*sys.argv[1:4])
