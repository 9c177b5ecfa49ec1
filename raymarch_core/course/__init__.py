"""The course tools: the lessons' catalogue and graders, the HTML workbook, the live preview."""
