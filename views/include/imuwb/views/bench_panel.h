// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The Bench dock (issue 16, points 1 and 6): the further boards on the bench beside the main
// connection, each on its own port (device::BenchConnections): its id (given, or the identity
// its stream sent), protocol, rate, lost samples and recording; Add / Remove, Record, and
// Calibrate, which opens a wizard of its own on that board's stream, saving under its id.

#include <QMap>
#include <QPointer>
#include <QTimer>
#include <QWidget>
#include <functional>

class QTableWidget;
class QPushButton;
class QLabel;

namespace imuwb::device {
class BenchConnections;
}

namespace imuwb::views {

class CalibrationWizard;

class BenchPanel : public QWidget {
    Q_OBJECT
  public:
    // `recording_folder` gives the folder recordings go to when Record is pressed.
    BenchPanel(device::BenchConnections& boards, std::function<QString()> recording_folder,
               QWidget* parent = nullptr);
    ~BenchPanel() override;
    // What Add does after its dialog (and what a test calls): "" when added, else why not.
    QString addBoard(const QString& port, const QString& protocol, const QString& name = {},
                     qint32 baud = 921600);
    void removeBoard(int row);
    // Opens (once per board) the board's own wizard; nullptr for a row out of range.
    CalibrationWizard* calibrate(int row);
    // Starts or stops the row's recording; "" when done, else why not.
    QString toggleRecording(int row);
    // Makes the row's board the reference of the main board (the paper's experiment 1: a second
    // device beside the board): the row is removed, its port closed, and referenceRequested()
    // asks the Reference device dock to open it. false for a row out of range.
    bool useAsReference(int row);
    QTableWidget* table() const { return table_; }
    void refresh();

  signals:
    void referenceRequested(const QString& port, const QString& protocol);

  private:
    void showAddDialog();
    void updateButtons();
    int selectedRow() const;
    device::BenchConnections& boards_;
    std::function<QString()> recording_folder_;
    QTableWidget* table_ = nullptr;
    QPushButton *remove_ = nullptr, *calibrate_ = nullptr, *record_ = nullptr,
                *reference_ = nullptr;
    QLabel* status_ = nullptr;
    QTimer refresh_timer_;
    // The open wizards, by the board's session (a row's index moves when one above is removed).
    QMap<const void*, QPointer<CalibrationWizard>> wizards_;
};

}  // namespace imuwb::views
