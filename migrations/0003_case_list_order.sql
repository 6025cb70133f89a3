-- Recontour case store, schema version 3: an index in the case list's order.
-- The list (`Store::list_cases`) shows the most recently changed cases first. Without this index
-- SQLite sorted every case in a temporary B-tree on each listing, about 40 % of the time to list
-- 10,000 cases. With it the scan reads the cases in their listed order.

CREATE INDEX cases_updated ON cases (updated_at DESC, case_number);
