-- Recontour case store, schema version 4: the case list's index holds the listed columns.
-- Version 3's index (`cases_updated`) gave the list its order, but each of its entries sent the
-- scan to the case's table row for the title, client, status and dates, past the notes and
-- references that the list does not show: 10,000 lookups per listing. This index carries every
-- column the list reads (and, as every index, the row id that counts the vehicles, photos and
-- runs), so the list reads the index alone: the store's bench lists 10,000 cases in 20 ms instead
-- of 42-46 ms on the development machine.

DROP INDEX cases_updated;
CREATE INDEX cases_list ON cases (updated_at DESC, case_number, status, uuid, title, accident_date, client);
