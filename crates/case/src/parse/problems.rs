//! The problems found in a case file, each with its key path and position.

use std::ops::Range;

use crate::error::Problem;

/// Every problem found so far, each with the byte offset it was found at (for sorting).
pub(super) struct Problems<'t> {
    text: &'t str,
    found: Vec<(Option<usize>, Problem)>,
}

impl<'t> Problems<'t> {
    /// An empty list for the case text `text` (positions are computed against it).
    pub(super) fn new(text: &'t str) -> Self {
        Problems {
            text,
            found: Vec::new(),
        }
    }

    /// Record a problem at `span` (a byte range of the text; `None` when there is no
    /// place to point at) under the dotted key path `key`.
    pub(super) fn push(
        &mut self,
        span: Option<Range<usize>>,
        key: impl Into<String>,
        reason: impl Into<String>,
    ) {
        let (line, column) = match &span {
            Some(s) => {
                let (l, c) = line_col(self.text, s.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        self.found.push((
            span.map(|s| s.start),
            Problem {
                line,
                column,
                key: key.into(),
                reason: reason.into(),
            },
        ));
    }

    /// Whether nothing was found.
    pub(super) fn is_empty(&self) -> bool {
        self.found.is_empty()
    }

    /// The problems by position in the text; those without a position last, in the order
    /// they were found.
    pub(super) fn into_sorted(self) -> Vec<Problem> {
        let mut found = self.found;
        found.sort_by_key(|(off, _)| off.unwrap_or(usize::MAX));
        found.into_iter().map(|(_, p)| p).collect()
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub(super) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut off = offset.min(text.len());
    while off > 0 && !text.is_char_boundary(off) {
        off -= 1;
    }
    let before = &text[..off];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let col = before[line_start..].chars().count() + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_characters() {
        let t = "ab\nµc d\n";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 3), (2, 1));
        assert_eq!(line_col(t, 6), (2, 3)); // 'µ' is two bytes
        assert_eq!(line_col(t, 1000), (3, 1));
        assert_eq!(line_col(t, 4), (2, 1)); // inside 'µ': clamps back
    }
}
