"""Drop duplicate <script> entries from every page.

Jupyter Book 1.0.4 with sphinx-thebe 0.3.1 and sphinx-togglebutton emits their inline
configuration scripts twice per page; the second ``const THEBE_JS_URL`` is a JavaScript
SyntaxError in the browser console. This keeps the first of each identical script.
"""


def _dedupe(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, kept = set(), []
    for js in scripts:
        attrs = getattr(js, "attributes", {}) or {}
        # the same script is registered once with filename None and once with ''
        key = (getattr(js, "filename", None) or "", attrs.get("body"), attrs.get("src"))
        if key in seen:
            continue
        seen.add(key)
        kept.append(js)
    context["script_files"] = kept


def setup(app):
    app.connect("html-page-context", _dedupe, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
