#!/usr/bin/python3
"""The parameter tables agree with the code and the YAML, so they cannot drift.

The tables are in docs/parameters.md (TABLES), one section per nodelet; README.md's section of
each nodelet links its table there (a `[`config/X.yaml`](docs/parameters.md#anchor)` link to a
heading that exists). For every `Parameters (`config/X.yaml` ...)` table of docs/parameters.md
(and the heads' description):
- its rows are exactly the keys of config/X.yaml (nested keys as `head/key`);
- each row's default equals the YAML value;
- each row's type, range and unit equal the parameter's declaration in the code
  (the `s->add("name", &field, lo, hi, "unit")` calls of the declare() functions in src/ros/);
- rows marked *live* are exactly the parameters of cfg/Prediction.cfg, with its default and
  range.
Prints one line per disagreement and exits 1 on any; `--xunit FILE` also writes a JUnit XML
result (one test case per table) for catkin's run_tests.
"""
import math
import os
import re
import sys
import xml.sax.saxutils

import yaml

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
# Where the parameter tables are (relative to ROOT), and the README that links them.
TABLES = 'docs/parameters.md'
README = 'README.md'

# config file -> the declare() functions (file, signature) whose add() calls declare its keys.
SOURCES = {
    'simulator.yaml': [('src/ros/simulator_params.cpp', 'void declare(SimulatorParams*')],
    'prediction.yaml': [('src/ros/prediction_params.cpp', 'void declare(PredictionParams*')],
    'rebound.yaml': [('src/ros/rebound_params.cpp', 'void declare(ReboundNodeParams*')],
    'demo_scorer.yaml': [('src/ros/scorer_params.cpp', 'void declare(ScorerParams*')],
    'return_planner.yaml': [('src/ros/return_planner_params.cpp',
                             'void declare(ReturnPlannerParams*')],
    'stereo_triangulation.yaml': [('src/ros/stereo_params.cpp', 'void declare(StereoParams*')],
    'spin_estimation.yaml': [('src/ros/spin_estimation_params.cpp',
                              'void declare(SpinEstimationParams*')],
    'pan_tilt_tracker.yaml': [('src/ros/pan_tilt_tracker_params.cpp',
                               'void declare(PanTiltTrackerParams*')],
    'pan_tilt_heads.yaml': [('src/ros/pan_tilt_head_config.cpp', 'void declareLimits('),
                            ('src/ros/pan_tilt_head_config.cpp', 'void declareBase('),
                            ('src/ros/pan_tilt_head_config.cpp', 'std::string readHeads('),
                            ('src/ros/pan_tilt_heads.cpp', 'void declare(PanTiltHeadsParams*')],
}
LIVE_CFG = ('prediction.yaml', 'cfg/Prediction.cfg')


def read(path):
    with open(os.path.join(ROOT, path), encoding='utf-8') as f:
        return f.read()


def number(text):
    """A number as the README or the code writes it: 1e-3, -M_PI / 2, 2π, -π/2."""
    t = text.strip().replace('M_PI', 'pi').replace('π', '*pi').replace('−', '-')
    t = re.sub(r'(^|[-+(/\s])\*pi', r'\1pi', t)
    if not re.fullmatch(r'[-+*/().\sepi0-9]+', t):
        raise ValueError('not a number: ' + text)
    return float(eval(t, {'__builtins__': {}}, {'pi': math.pi}))


def body_of(source, signature):
    """The text of the function starting at `signature` up to its closing brace at column 0."""
    start = source.find(signature)
    if start < 0:
        return None
    end = source.find('\n}', start)
    return source[start:end]


def split_args(text):
    """Top-level comma split (braces and quotes kept together)."""
    out, depth, cur, quoted = [], 0, '', False
    for ch in text:
        if ch == '"':
            quoted = not quoted
        if not quoted and ch in '{(':
            depth += 1
        if not quoted and ch in '})':
            depth -= 1
        if ch == ',' and depth == 0 and not quoted:
            out.append(cur.strip())
            cur = ''
        else:
            cur += ch
    if cur.strip():
        out.append(cur.strip())
    return out


def declarations(yaml_file):
    """name -> dict(kind='number'|'int'|'plain'|'enum', lo, hi, unit, allowed) from the code."""
    decl = {}
    for path, signature in SOURCES[yaml_file]:
        body = body_of(read(path), signature)
        if body is None:
            raise RuntimeError(f'{path}: no "{signature}" (the parameter declarations moved? '
                               'update SOURCES in test/docs/check_readme_params.py)')
        for m in re.finditer(r'\badd\("(\w+)",\s*&([^;]*)\);', body):
            name, args = m.group(1), split_args(m.group(2))[1:]
            d = {'kind': 'plain'}
            if args and args[0].startswith('{'):
                d = {'kind': 'enum', 'allowed': re.findall(r'"([^"]*)"', args[0])}
                if not d['allowed']:
                    d = {'kind': 'plain'}
            elif len(args) == 2:
                d = {'kind': 'int', 'lo': number(args[0]), 'hi': number(args[1]), 'unit': '-'}
            elif len(args) == 3:
                d = {'kind': 'number', 'lo': number(args[0]), 'hi': number(args[1]),
                     'unit': args[2].strip('"')}
            decl[name] = d
    return decl


def flatten(node, prefix=''):
    out = {}
    for k, v in node.items():
        if isinstance(v, dict):
            out.update(flatten(v, prefix + k + '/'))
        else:
            out[prefix + k] = v
    return out


def cell(text):
    return text.strip().strip('`').strip()


def readme_tables(readme):
    """config file -> list of (line number, row cells) of its parameter table."""
    tables = {}
    lines = readme.split('\n')
    i = 0
    while i < len(lines):
        m = re.search(r'`config/(\w+\.yaml)`', lines[i])
        header = None
        if m and ('Parameters' in lines[i] or "heads' description" in lines[i]):
            j = i
            while j < len(lines) and not lines[j].startswith('| parameter |'):
                if j > i + 4:
                    break
                j += 1
            if j < len(lines) and lines[j].startswith('| parameter |'):
                header = [cell(c) for c in lines[j].strip('|').split('|')]
                rows = []
                k = j + 2
                while k < len(lines) and lines[k].startswith('|'):
                    cells = [c.strip() for c in re.split(r'(?<!\\)\|', lines[k].strip().strip('|'))]
                    row = dict(zip(header, cells))
                    for key in ('parameter', 'type', 'default', 'unit'):
                        row[key] = cell(row.get(key, ''))
                    rows.append((k + 1, row))
                    k += 1
                tables[m.group(1)] = rows
                i = k
                continue
        i += 1
    return tables


def same_default(readme_value, yaml_value):
    if isinstance(yaml_value, bool):
        return readme_value == ('true' if yaml_value else 'false')
    if isinstance(yaml_value, (int, float)):
        try:
            return number(readme_value) == float(yaml_value)
        except ValueError:
            return False
    text = readme_value[1:-1] if readme_value in ('""', "''") else readme_value
    return text == ('' if yaml_value is None else str(yaml_value))


def check_table(yaml_file, rows):
    errors = []
    where = f'{TABLES}, table of config/{yaml_file}'
    values = flatten(yaml.safe_load(read('config/' + yaml_file)) or {})
    decl = declarations(yaml_file)
    names = [r['parameter'] for _, r in rows]
    for missing in sorted(set(values) - set(names)):
        errors.append(f'{where}: no row for `{missing}` (in config/{yaml_file})')
    for extra in sorted(set(names) - set(values)):
        errors.append(f'{where}: row `{extra}` is not in config/{yaml_file}')
    for line, r in rows:
        name = r['parameter']
        at = f'{TABLES}:{line} `{name}`'
        if name in values and not same_default(r['default'], values[name]):
            errors.append(f'{at}: default {r["default"]} but config/{yaml_file} has '
                          f'{values[name]!r}')
        d = decl.get(name.split('/')[-1])
        if d is None:
            errors.append(f'{at}: not declared in the code ({", ".join(s for s, _ in SOURCES[yaml_file])})')
            continue
        yv = values.get(name)
        if d['kind'] in ('plain', 'enum'):
            want_type = 'bool' if isinstance(yv, bool) else 'string'
        else:
            want_type = 'int' if d['kind'] == 'int' else 'double'
        if r['type'] != want_type:
            errors.append(f'{at}: type {r["type"]}, the code declares {want_type}')
        if d['kind'] in ('number', 'int'):
            m = re.fullmatch(r'\[(.+),(.+)\]', r['range'].replace(' ', ''))
            try:
                ok = m and number(m.group(1)) == d['lo'] and number(m.group(2)) == d['hi']
            except ValueError:
                ok = False
            if not ok:
                errors.append(f'{at}: range {r["range"]}, the code declares '
                              f'[{d["lo"]:g}, {d["hi"]:g}]')
            if r['unit'] != d['unit']:
                errors.append(f'{at}: unit {r["unit"]}, the code declares {d["unit"]}')
        elif d['kind'] == 'enum':
            listed = re.findall(r'`([^`]*)`', r['range']) or \
                [w.strip() for w in r['range'].replace('one of', '').split(',')]
            if listed != d['allowed']:
                errors.append(f'{at}: range {r["range"]}, the code allows {d["allowed"]}')
        elif r['range'] != '-' or r['unit'] != '-':
            errors.append(f'{at}: range/unit should be "-" for a {want_type}')
    return errors


def check_live(rows):
    """Rows marked *live* = the parameters of cfg/Prediction.cfg, with its defaults and ranges."""
    errors = []
    cfg = read(LIVE_CFG[1])
    live = {}
    for m in re.finditer(r'gen\.add\("(\w+)",\s*(\w+),\s*0,\s*"[^"]*",\s*([^)]*)\)', cfg):
        args = split_args(m.group(3))
        live[m.group(1)] = args
    marked = {r['parameter']: (line, r) for line, r in rows if '*live*' in r['meaning']}
    for name in sorted(set(live) - set(marked)):
        errors.append(f'{TABLES}: `{name}` is in {LIVE_CFG[1]} but its row is not marked *live*')
    for name in sorted(set(marked) - set(live)):
        errors.append(f'{TABLES}:{marked[name][0]} `{name}` is marked *live* but is not in '
                      f'{LIVE_CFG[1]}')
    for name in sorted(set(live) & set(marked)):
        line, r = marked[name]
        args = live[name]
        default = args[0].strip('"')
        if not same_default(r['default'], float(default) if re.fullmatch(r'[-+.e0-9]+', default)
                            else default):
            errors.append(f'{TABLES}:{line} `{name}`: default {r["default"]}, '
                          f'{LIVE_CFG[1]} has {default}')
        nums = [a for a in args[1:] if not a.startswith('edit_method')]
        if len(nums) == 2:
            m = re.fullmatch(r'\[(.+),(.+)\]', r['range'].replace(' ', ''))
            if not m or number(m.group(1)) != number(nums[0]) or number(m.group(2)) != number(nums[1]):
                errors.append(f'{TABLES}:{line} `{name}`: range {r["range"]}, {LIVE_CFG[1]} has '
                              f'[{nums[0]}, {nums[1]}]')
    return errors


def anchor(heading):
    """GitHub's anchor of a markdown heading: lower case, punctuation dropped, blanks to '-'."""
    return re.sub(r'[^\w\- ]', '', heading.strip().lower()).replace(' ', '-')


def check_links(yaml_file, tables_text, readme):
    """README.md links the table of config/yaml_file: [`config/X.yaml`](TABLES#anchor), the
    anchor a heading of TABLES whose section holds that table."""
    sections, current = {}, None
    for line in tables_text.split('\n'):
        if line.startswith('#'):
            current = anchor(line.lstrip('#'))
            sections[current] = ''
        elif current is not None:
            sections[current] += line + '\n'
    links = re.findall(r'\[`config/' + re.escape(yaml_file) + r'`\]\(' + re.escape(TABLES) +
                       r'#([\w-]+)\)', readme)
    if not links:
        return [f'{README}: no link [`config/{yaml_file}`]({TABLES}#...) to its parameter table']
    errors = []
    for a in links:
        if a not in sections:
            errors.append(f'{README}: link to {TABLES}#{a}: no such heading')
        elif f'`config/{yaml_file}`' not in sections[a] or '| parameter |' not in sections[a]:
            errors.append(f'{README}: {TABLES}#{a} holds no table of config/{yaml_file}')
    return errors


def main(argv):
    xunit = argv[argv.index('--xunit') + 1] if '--xunit' in argv else None
    tables_text, readme = read(TABLES), read(README)
    tables = readme_tables(tables_text)
    cases = []
    for yaml_file in sorted(SOURCES):
        if yaml_file not in tables:
            errs = [f'{TABLES}: no parameter table for config/{yaml_file} (a line with '
                    f'"Parameters (`config/{yaml_file}`" followed by a "| parameter |" table)']
        else:
            try:
                errs = check_table(yaml_file, tables[yaml_file])
                if yaml_file == LIVE_CFG[0]:
                    errs += check_live(tables[yaml_file])
            except (RuntimeError, ValueError, OSError, yaml.YAMLError) as e:
                errs = [f'config/{yaml_file}: {e}']
        errs += check_links(yaml_file, tables_text, readme)
        cases.append((yaml_file, errs))
    failed = 0
    for name, errs in cases:
        for e in errs:
            print(e)
        failed += bool(errs)
        n = len(tables.get(name, []))
        print(f'{"FAIL" if errs else "ok  "} config/{name}: {n} rows checked')
    if xunit:
        os.makedirs(os.path.dirname(os.path.abspath(xunit)), exist_ok=True)
        with open(xunit, 'w', encoding='utf-8') as f:
            f.write('<?xml version="1.0" encoding="utf-8"?>\n')
            f.write(f'<testsuite name="check_readme_params" tests="{len(cases)}" '
                    f'failures="{failed}" errors="0">\n')
            for name, errs in cases:
                case = name.replace('.yaml', '').replace('.', '_')
                f.write(f'  <testcase classname="ReadmeParams" name="{case}"')
                if errs:
                    msg = xml.sax.saxutils.escape('\n'.join(errs), {'"': '&quot;'})
                    f.write(f'>\n    <failure message="{msg}"/>\n  </testcase>\n')
                else:
                    f.write('/>\n')
            f.write('</testsuite>\n')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
