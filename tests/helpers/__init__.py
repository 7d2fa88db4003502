"""Shared test helpers.

* :mod:`tests.helpers.systems`: Drake systems' ports, feedthrough, FixValue, one update, two contexts;
* :mod:`tests.helpers.meshcat`: a ``Meshcat.StaticHtml()`` page decoded with ``msgpack``;
* :mod:`tests.helpers.browser`: headless Chromium screenshots of a page;
* :mod:`tests.helpers.cli`: ``simreg-drake`` as a subprocess or in process.
"""
