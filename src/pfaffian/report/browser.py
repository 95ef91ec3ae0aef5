"""How a headless browser opens a report: Chromium's flags and when the page is built.

Used by the browser test and the load-time benchmark (Debian's ``/usr/bin/chromium``
driven by Playwright); nothing here starts a browser.
"""

#: Command-line flags of a quiet, offline headless Chromium (no GPU, no sandbox in a
#: container, no background traffic). Give it a fresh ``--user-data-dir`` each time.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)

#: JavaScript condition: Bokeh has built the page's document (with its time slider).
BUILT_JS = (
    "() => window.Bokeh && Bokeh.documents.length > 0"
    " && Bokeh.documents[0].get_model_by_name('time_slider') !== null"
)
