"""A Fenwick (binary indexed) tree of two columns over the occupancy classes k = 1..cap.

``tree[k]`` holds the sums of ``(c[k] o[k], c[k] iw[k])`` over the classes of its range;
row ``cap`` (a power of two) holds the totals. :func:`build_tree` fills it in O(cap),
:func:`find` gives the class at which a column's prefix sum passes ``u`` in O(log cap),
and :func:`move` adds two changes along their update paths in O(log cap). The Fenwick
sampler (``_fenwick_sampler``) keeps one over the boxes and grows it as classes appear.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True)
def build_tree(c, wt, tree, cap):
    """Fill the Fenwick tree (rows 1..cap, which must be zero) from the counts ``c`` and the
    weights ``wt[k] = (o, iw, ...)[k]``; O(cap). Every node up to cap passes its sum on to
    its parent, the nodes above the last class (N < k <= cap, no class of their own)
    included: else the classes under them would be missing from the total."""
    N = c.size - 1
    for k in range(1, cap + 1):
        if k <= N:
            tree[k, 0] += c[k] * wt[k, 0]
            tree[k, 1] += c[k] * wt[k, 1]
        parent = k + (k & -k)
        if parent <= cap:
            tree[parent, 0] += tree[k, 0]
            tree[parent, 1] += tree[k, 1]


@njit(cache=True)
def find(tree, cap, col, u):
    """Smallest index k with prefix sum of column ``col`` > ``u`` (u in [0, total))."""
    pos = 0
    step = cap
    while step > 0:
        nxt = pos + step
        if nxt <= cap and tree[nxt, col] <= u:
            pos = nxt
            u -= tree[nxt, col]
        step >>= 1
    return pos + 1


@njit(cache=True)
def move(tree, cap, a, da0, da1, b, db0, db1):
    """Add (da0, da1) at index a and (db0, db1) at index b (0 = no index), walking the
    two Fenwick update paths until they meet and the rest once with the summed change."""
    i, j = a, b
    if i == 0:
        i = j
        da0, da1, db0, db1 = db0, db1, 0.0, 0.0
    elif j == 0:
        j = i
        db0 = db1 = 0.0
    while i != j:
        if i < j:
            tree[i, 0] += da0
            tree[i, 1] += da1
            i += i & -i
        else:
            tree[j, 0] += db0
            tree[j, 1] += db1
            j += j & -j
    d0 = da0 + db0
    d1 = da1 + db1
    if d0 == 0.0 and d1 == 0.0:  # e.g. constant rates: the rest of the path is unchanged
        return
    while i <= cap:
        tree[i, 0] += d0
        tree[i, 1] += d1
        i += i & -i
