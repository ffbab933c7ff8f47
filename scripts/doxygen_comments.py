# SPDX-License-Identifier: BSD-3-Clause
# Turns the plain // declaration comments of public headers into Doxygen comments, in place:
# the file's opening paragraph gets "/// \file", full-line comments at namespace or class scope
# become ///, trailing comments on declarations become ///<. Comments inside function bodies,
# "}  // namespace" and "#endif  // GUARD" stay as they are. Displayed lines (formulas, tables,
# code: a run of lines indented by 3 or more after a blank comment line) are indented to 5 so that
# Doxygen shows them preformatted. Running it again changes nothing.
#
#   python3 scripts/doxygen_comments.py lib/dlm/foo.h ...
import re, sys

def convert(text):
    lines = text.split('\n')
    out = []
    stack = []  # 'scope' (namespace/class/struct/enum/extern) or 'body'
    pending = ''  # code since last brace decision, to classify '{'
    top = True
    prev_trailing_col = None
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        in_scope = all(s == 'scope' for s in stack)
        new = line
        if top and i == 0 and stripped.startswith('///'):
            top = False  # converted before
        if top:
            if stripped.startswith('//'):
                if i == 0:
                    out.append('/// \\file')
                new = re.sub(r'^//', '///', line)
                out.append(new)
                continue
            top = False
        m_full = re.match(r'^(\s*)//(?!/)(.*)$', line)
        if m_full:
            col = len(m_full.group(1))
            if in_scope:
                if prev_trailing_col is not None and col == prev_trailing_col:
                    new = m_full.group(1) + '///<' + m_full.group(2)
                    out.append(new)
                    continue
                new = m_full.group(1) + '///' + m_full.group(2)
            out.append(new)
            continue
        prev_trailing_col = None
        # split code and trailing comment (ignore // inside string literals roughly)
        code, comment = line, None
        m = re.match(r'^(.*?[^\s/].*?)(\s+)//(?!/)(.*)$', line)
        if m and m.group(1).count('"') % 2 == 0:
            code, comment = m.group(1), m.group(3)
            gap = m.group(2)
        cs = code.strip()
        if comment is not None and in_scope and not cs.startswith(('#', '}', '//')) \
                and (cs.endswith(';') or cs.endswith(',') or cs.endswith('{') is False and re.search(r'\w', cs)):
            if cs.endswith(';') or cs.endswith(','):
                new = code + gap + '///<' + comment
                prev_trailing_col = len(code) + len(gap)
        out.append(new)
        # brace tracking on the code part (strings/chars ignored roughly)
        c = re.sub(r'"(\\.|[^"\\])*"', '""', code)
        c = re.sub(r"'(\\.|[^'\\])*'", "''", c)
        for ch in c:
            if ch == '{':
                head = pending
                kind = 'scope' if re.search(r'\b(namespace|class|struct|enum|union)\b[^;()]*$|extern\s+"', head) else 'body'
                stack.append(kind)
                pending = ''
            elif ch == '}':
                if stack: stack.pop()
                pending = ''
            elif ch == ';':
                pending = ''
            else:
                pending += ch
        pending += ' '
    return '\n'.join(out)

def displays(text):
    lines = text.split('\n')
    out = list(lines)
    i = 0
    n = len(lines)
    def doc(l):
        m = re.match(r'^(\s*)///(?![/<])(.*)$', l)
        return m
    while i < n:
        m = doc(lines[i])
        if m and m.group(2).strip() == '' and i + 1 < n:
            # a run after a blank doc line
            j = i + 1
            run = []
            while j < n:
                mj = doc(lines[j])
                if not mj or mj.group(2).strip() == '':
                    break
                run.append(j)
                j += 1
            if run:
                texts = [doc(lines[k]).group(2) for k in run]
                inds = [len(t) - len(t.lstrip(' ')) for t in texts]
                first = texts[0].lstrip()
                if min(inds) >= 3 and not first.startswith(('* ', '- ', '\\')):
                    add = max(0, 5 - min(inds))
                    for k in run:
                        mk = doc(lines[k])
                        out[k] = mk.group(1) + '///' + ' ' * add + mk.group(2)
            i = j
        else:
            i += 1
    return '\n'.join(out)


for p in sys.argv[1:]:
    s = open(p).read()
    open(p, 'w').write(displays(convert(s)))
