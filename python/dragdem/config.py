"""Configuration helpers added to dragdem.Config (the class is C++'s)."""
import os
import tomllib

from ._core import Config


def load_config(path, overrides=()):
    """Reads a TOML configuration and applies 'section.key=value' overrides, as
    `dragdem run PATH --set ...` does; raises dragdem.Error with the command
    line's message on a bad file, key or value."""
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bytes):
        raise TypeError(f"load_config: path = {path!r}: expected a path (str or os.PathLike)")
    c = Config.load(os.fspath(path))
    if overrides:
        c.set([overrides] if isinstance(overrides, str) else list(overrides))
    return c


def _to_dict(self):
    """Every resolved value as a nested dict {section: {key: value}} (what
    to_toml() says; optional keys that are unset are absent)."""
    return tomllib.loads(self.to_toml())


def _get(self, key, default=None):
    """The resolved value of 'section.key' (default when it is unset)."""
    section, _, name = key.partition(".")
    return self.to_dict().get(section, {}).get(name, default)


def _with(self, *assignments):
    """A copy with these 'section.key=value' overrides applied."""
    c = self.copy()
    c.set(list(assignments))
    return c


def _repr(self):
    return f"<dragdem.Config from {self.source or '<defaults>'}>"


Config.to_dict = _to_dict
Config.get = _get
Config.with_overrides = _with
Config.__repr__ = _repr
