"""What every figure of hgchan shares: the Agg backend, the file check and the save.

matplotlib is imported by :func:`pyplot` only, when a figure is drawn (never at ``import
hgchan`` or ``import hgchan.plotting``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hgchan.errors import InputError

__all__ = ["DPI", "GEL_COLORS", "LEGEND_STYLE", "check_path", "pyplot", "save_figure"]

DPI = 120
#: gel 1 (receiver), gel 2 (sender)
GEL_COLORS = ("tab:blue", "tab:orange")
#: legends above the panel, right of its (left-aligned) title: they never hide the data
LEGEND_STYLE = dict(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=3, fontsize=8,
                    frameon=False, borderaxespad=0.2)


def pyplot() -> Any:
    """``matplotlib.pyplot``, with the Agg backend unless pyplot was imported already."""
    import sys
    import warnings

    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        # no display needed; a notebook (or a script) that chose a backend keeps it, so
        # hgchan's figures show inline there
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # a figure whose decorations do not fit tight_layout's solver is still drawn (only
    # less tightly); the warning says nothing the user can act on, so it stays off stderr
    warnings.filterwarnings("ignore", message=r".*[Tt]ight[ _]?layout", category=UserWarning)
    return plt


def save_figure(fig: Any, path: str | Path, *, dpi: int = DPI) -> Path:
    """Save ``fig`` to ``path`` (format from the suffix) and close it.

    Raises:
        InputError: naming ``plot`` if the file cannot be written or the suffix is no
            format.
    """
    plt = pyplot()
    path = Path(path)
    try:
        fig.savefig(path, dpi=dpi, format=path.suffix.lstrip(".").lower() or "png")
    except OSError as exc:
        raise InputError("plot", str(path), f"cannot be written ({exc.strerror or exc})"
                         ) from None
    except ValueError as exc:  # unknown format from the suffix
        raise InputError("plot", str(path), f"cannot be saved: {exc}") from None
    finally:
        plt.close(fig)
    return path


def check_path(path: str | Path) -> Path:
    """Fail early (before a simulation) if a figure cannot be saved to ``path``."""
    path = Path(path)
    if not path.parent.is_dir():
        raise InputError("plot", str(path), "cannot be written (no such directory)")
    if path.is_dir():
        raise InputError("plot", str(path), "is a directory")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    formats = FigureCanvasAgg.get_supported_filetypes()
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in formats:
        raise InputError("plot", str(path), "needs a file name ending in one of "
                         + ", ".join(f".{f}" for f in sorted(formats)) + " (e.g. .png)")
    return path
