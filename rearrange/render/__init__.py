"""Figures and animations (matplotlib and PIL, imported only when drawing).

``rearrange.render`` is both this subpackage and the public drawing function: importing a
submodule (``rearrange.render.grid``) rebinds the package attribute to this module, so the
module itself is made callable and forwards to :func:`rearrange.draw`.
"""
import sys
import types


class _CallableModule(types.ModuleType):
    def __call__(self, *args, **kwargs):
        from rearrange import draw

        return draw(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
