"""``skyroute serve``: a page and a JSON API over one map (``pip install "skyroute[web]"``)."""

from .app import MapSource, create_app

__all__ = ["MapSource", "create_app"]
