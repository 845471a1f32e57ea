"""``python -m hgchan.cli COMMAND ...``: the same as the ``hgchan`` console script."""

from hgchan._start import main

main()
