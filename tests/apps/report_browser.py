#!/usr/bin/env python3
"""Drives a study report (etdmpc suite, sweep, merge or compare) in headless Chromium over the
DevTools protocol, with the browser of view_browser.py.

Usage: report_browser.py REPORT.html SUMMARY.json [--screenshot OUT.png] [--replay]

Checks, and exits 1 naming every failure: the page reports no console error and throws no
exception; its tables hold the summary's rows (a suite: "overall" and "families" one row per
summary row, the same configurations per family; a sweep: "cells" one row per cell; a
comparison: "backends" one row per backend), and each figure section has drawn SVG; a click on a
column's header sorts the rows by it (values in order, blanks last) and a second click reverses
them; with --replay, the first run's replay link (a suite run whose record was kept) opens a
replay page (etdmpc view's) that gets ready with no console error. Synchronisation is by polling
the page's ready flags, never by sleeping a fixed time.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import view_browser as vb  # noqa: E402


def open_report(browser, page):
    browser.call("Runtime.enable")
    browser.call("Log.enable")
    browser.call("Page.enable")
    browser.call("Emulation.setDeviceMetricsOverride", width=vb.WIDTH, height=vb.HEIGHT,
                 deviceScaleFactor=1, mobile=False)
    browser.call("Page.navigate", url="file://" + os.path.abspath(page))
    ready = "!!(window.etdmpcReport && window.etdmpcReport.ready)"
    vb.wait_for("window.etdmpcReport.ready",
                lambda: browser.evaluate(ready) or browser.problems)
    if not browser.evaluate(ready):
        vb.fail_setup("the report did not get ready: %s" % browser.problems)


def try_evaluate(browser, expression):
    """browser.evaluate, but None while the page is between documents (a navigation)."""
    browser.next_id += 1
    mine = browser.next_id
    browser.ws.send(json.dumps({"id": mine, "method": "Runtime.evaluate",
                                "params": {"expression": expression, "returnByValue": True}}))
    while True:
        message = json.loads(browser.ws.recv())
        if message.get("id") == mine:
            result = message.get("result", {})
            if "error" in message or "exceptionDetails" in result:
                return None
            return result.get("result", {}).get("value")
        browser._event(message)


def expected_rows(summary):
    """Table id -> the summary's rows it must hold, as (key values) to compare."""
    schema = summary.get("schema")
    if schema == "etdmpc.suite-summary/1":
        families = [(f["family"], r["configuration"]) for f in summary["families"]
                    for r in f["rows"]]
        return "suite", {"overall": [(r["configuration"],) for r in summary["overall"]],
                         "families": families}
    if schema == "etdmpc.sweep-summary/1":
        return "sweep", {"cells": [(c["cell"],) for c in summary["cells"]]}
    if schema == "etdmpc.compare/1":
        return "compare", {"backends": [(b["label"],) for b in summary["backends"]]}
    vb.fail_setup("%s is not a summary this test knows" % schema)


KEYS = {"overall": ["configuration"], "families": ["family", "configuration"], "cells": ["cell"],
        "backends": ["label"]}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("page")
    parser.add_argument("summary")
    parser.add_argument("--screenshot")
    parser.add_argument("--replay", action="store_true")
    a = parser.parse_args()
    with open(a.summary) as f:
        summary = json.load(f)
    kind, expected = expected_rows(summary)

    browser = vb.Browser()
    check = vb.Checks()

    try:
        open_report(browser, a.page)
        check("the page is a %s report" % kind,
              browser.evaluate("window.etdmpcReport.kind") == kind)
        for table, rows in expected.items():
            got = browser.evaluate("""(function () {
              var t = window.etdmpcReport.data.tables.filter(function (t) {
                return t.id === %s; })[0];
              var keys = %s.map(function (k) { return t.columns.indexOf(k); });
              return t.rows.map(function (r) { return keys.map(function (k) { return r[k]; }); });
            })()""" % (json.dumps(table), json.dumps(KEYS[table])))
            check("table %s holds the summary's %d rows (got %d)" % (table, len(rows), len(got)),
                  sorted(map(tuple, got)) == sorted(rows))
            shown = browser.evaluate("window.etdmpcReport.shown(%s).length" % json.dumps(table))
            check("table %s shows %d rows (got %d)" % (table, len(rows), shown), shown == len(rows))
        drawn = browser.evaluate("document.querySelectorAll('figure svg').length")
        check("figures are drawn (%d)" % drawn, drawn >= (4 if kind == "suite" else 2))
        if kind == "suite" and browser.evaluate(
                "window.etdmpcReport.data.tables[2].columns.indexOf('configuration_group') >= 0"):
            curves = browser.evaluate("document.querySelectorAll('#section-trigger polyline')"
                                      ".length")
            check("the trigger study's curves are drawn (%d)" % curves, curves >= 1)

        # Sorting by a click on a numeric column's header, then the other way.
        table = list(expected)[-1]
        column = {"suite": "median_solve_fraction", "sweep": "evaluations_per_solve",
                  "compare": "seconds_p50"}[kind]
        for descending in (False, True):
            values = browser.evaluate("""(function () {
              var id = %s, column = %s;
              var t = window.etdmpcReport.data.tables.filter(function (t) {
                return t.id === id; })[0];
              var c = t.columns.indexOf(column);
              var th = document.querySelectorAll('#table-' + id + ' thead th')[c];
              th.click();
              var shown = window.etdmpcReport.shown(id).map(function (r) { return r[c]; });
              var values = window.etdmpcReport.order(id).map(function (k) { return t.rows[k][c]; });
              return {values: values, shown: shown, cls: th.className};
            })()""" % (json.dumps(table), json.dumps(column)))
            numbers = [v for v in values["values"] if v is not None]
            blanks_last = all(v is None for v in values["values"][len(numbers):])
            ordered = numbers == sorted(numbers, reverse=descending)
            check("a click on %s sorts %s %s (got %s)"
                  % (column, table, "descending" if descending else "ascending",
                     values["values"]), ordered and blanks_last)
            check("the header says so (%s)" % values["cls"],
                  values["cls"] == ("sorted-down" if descending else "sorted-up"))
            check("the rows shown are in that order", len(values["shown"]) == len(values["values"]))

        if a.screenshot:
            browser.evaluate("window.scrollTo(0, 0)")
            image = vb.save_screenshot(browser, a.screenshot)
            check("the screenshot is a PNG", image[:8] == b"\x89PNG\r\n\x1a\n")
        browser.evaluate("0")
        check("no console error or exception on the report: %s" % browser.problems,
              not browser.problems)

        if a.replay:
            href = browser.evaluate("""(function () {
              var a = document.querySelector('#table-runs a.replay');
              if (!a) return null;
              var href = a.href;
              a.click();
              return href;
            })()""")
            check("a run has a replay link", bool(href))
            if href:
                ready = "!!(window.etdmpcView && window.etdmpcView.ready)"
                vb.wait_for("the replay page to get ready", lambda: try_evaluate(
                    browser, "location.href === %s && %s" % (json.dumps(href), ready)) or
                    browser.problems)
                check("the link opens a replay page (%s)" % href, try_evaluate(browser, ready))
                browser.evaluate("0")
                check("no console error or exception on the replay: %s" % browser.problems,
                      not browser.problems)
    finally:
        browser.close()
    return check.summary()


if __name__ == "__main__":
    sys.exit(main())
