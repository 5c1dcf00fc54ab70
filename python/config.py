# The run configuration as classes: one dataclass per section of run --config's YAML (Config,
# OdometryConfig, NdtConfig, ...). They are built when the module loads from the library's own
# key table, so their names, types, defaults and meanings are the CLI's and cannot drift from it.
# This text runs inside the module's namespace (`_config_keys`, `_resolve_config` are its own).
import dataclasses as _dataclasses


def _config_classes():
    keys = {k["key"]: k for k in _config_keys()}
    defaults = _resolve_config({}, "default")
    types = {"bool": bool, "int": int, "float": float, "str": str, "list[float]": list}
    built = {}

    def class_name(path):
        return (path[-1].capitalize() if path else "") + "Config"

    def section_doc(path, d):
        head = "The '" + ".".join(path) + "' section" if path else "The run configuration"
        lines = [head + " of run --config (docs/config.md): each key, its default and paper mode's value."]
        for name, value in d.items():
            key = ".".join(path + [name])
            if isinstance(value, dict):
                lines.append(f"  {name}: {class_name(path + [name])}")
            else:
                k = keys[key]
                lines.append(f"  {name} ({k['type']}) = {k['default']} (paper: {k['paper']}): {k['meaning']}")
        return "\n".join(lines)

    def make(path, d):
        fields = []
        for name, value in d.items():
            if isinstance(value, dict):
                cls = make(path + [name], value)
                fields.append((name, cls, _dataclasses.field(default_factory=cls)))
            else:
                kind = types[keys[".".join(path + [name])]["type"]]
                default = (_dataclasses.field(default_factory=lambda v=value: list(v)) if kind is list
                           else _dataclasses.field(default=kind(value)))
                fields.append((name, kind, default))
        cls = _dataclasses.make_dataclass(class_name(path), fields, slots=True)
        cls.__doc__ = section_doc(path, d)
        cls.__module__ = __name__
        cls._path = tuple(path)
        cls.to_dict = _to_dict
        cls.from_dict = classmethod(_from_dict)
        built[cls.__name__] = cls
        return cls

    make([], defaults)
    built["Config"].preset = classmethod(_preset)
    return built


def _to_dict(self):
    """The section as a nested dict of plain values: the keys of run --config's YAML."""
    out = {}
    for f in _dataclasses.fields(self):
        v = getattr(self, f.name)
        out[f.name] = v.to_dict() if _dataclasses.is_dataclass(v) else (list(v) if isinstance(v, list) else v)
    return out


def _from_dict(cls, d, mode=None):
    """The section from a dict with some of its keys, as run --config reads them: the mode's preset
    (mode=, else the dict's `mode`, else default), then the given keys. Unknown keys and bad values
    are ValueErrors naming the key."""
    wrapped = d
    for part in reversed(cls._path):
        wrapped = {part: wrapped}
    resolved = _resolve_config(wrapped, mode)
    for part in cls._path:
        resolved = resolved[part]
    return _from_resolved(cls, resolved)


def _from_resolved(cls, d):
    values = {}
    for f in _dataclasses.fields(cls):
        values[f.name] = _from_resolved(f.type, d[f.name]) if isinstance(f.type, type) and _dataclasses.is_dataclass(
            f.type) else (list(d[f.name]) if f.type is list else f.type(d[f.name]))
    return cls(**values)


def _preset(cls, mode):
    """Every key at the values of `mode` (default | paper), as run --print-config --mode prints them."""
    return cls.from_dict({}, mode)


globals().update(_config_classes())
